#pragma once
// The sweep folder as the runner, the merge and the Slurm script read it (sweep_runner.hpp has its
// layout): each point's state on disk, the manifest built from the states, JSON written aside.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace octane::experiments::sweep_folder {

using Json = nlohmann::ordered_json;

/// A JSON file; octane::Error naming it when it is not valid JSON.
Json readJson(const std::filesystem::path& p);
/// Written aside and renamed (files.hpp).
void writeJsonAtomically(const std::filesystem::path& p, const Json& j);
/// Creates `dir` and checks that it can be written: octane::Error "--output DIR: ..." otherwise.
void checkWritableFolder(const std::filesystem::path& dir);

/// What is on disk for one point.
struct PointState {
  std::string status = "pending";  // "complete" | "failed" | "pending"
  Json record;                     // point.json or failed/<id>.json
};

/// The state of point `id` in the sweep folder `dir`.
PointState scanPoint(const std::filesystem::path& dir, const std::string& id);

/// The manifest from its header (everything but the points), the points and their states.
Json manifest(const Json& header, const Json& points, const std::vector<PointState>& states);

}  // namespace octane::experiments::sweep_folder
