#pragma once
// The sweep folder as the runner, the merge and the Slurm script read it (sweep_runner.hpp has its
// layout): each point's state on disk, the manifest built from the states, JSON written aside.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace octane::experiments::sweep_folder {

using Json = nlohmann::ordered_json;

/// A JSON file; octane::Error naming it when it is not valid JSON.
Json readJson(const std::filesystem::path& p);
/// Written aside and renamed (files.hpp).
void writeJsonAtomically(const std::filesystem::path& p, const Json& j);
/// SHA-256 of `bytes` (OpenSSL), 64 lower-case hex digits: point ids and file lists.
std::string sha256Hex(const std::string& bytes);

/// Creates `dir` and checks that it can be written: octane::Error "--output DIR: ..." otherwise.
void checkWritableFolder(const std::filesystem::path& dir);

/// What is on disk for one point.
struct PointState {
  std::string status = "pending";  // "complete" | "failed" | "pending" | "damaged"
  Json record;                     // point.json or failed/<id>.json
  std::string problem;             // damaged: the file and what is wrong with it
  /// The state of the point's own folder (its own runs), before the runs it shares from other
  /// points are looked at (resolveShared): what decides whether the point is (re-)run. Equal to
  /// `status` unless a shared run's source is not complete.
  std::string own = "pending";
};

/// How much scanPoint checks of a complete point against the file list of its point.json: that
/// every listed file is there with its size (Sizes, a stat per file), or also its SHA-256
/// (Contents, a read of every file).
enum class Check { Sizes, Contents };

/// The file list of a point folder as point.json records it: every regular file below `folder`
/// but point.json, with its path relative to the folder, its size and its SHA-256 (hex).
Json fileList(const std::filesystem::path& folder);

/// "" when `folder` holds every file of `record`'s list as listed; else the first difference,
/// naming the file ("points/<id>/small/comparison.csv: 120 bytes, point.json lists 530").
std::string checkPointFiles(const std::filesystem::path& folder, const Json& record, Check check);

/// The state of point `id` in the sweep folder `dir`: complete only when its point.json reads and
/// its files check (else damaged, with the problem), failed when failed/<id>.json exists.
PointState scanPoint(const std::filesystem::path& dir, const std::string& id,
                     Check check = Check::Contents);

/// The file a point keeps its own runs' metrics in (every metric key, full precision): the
/// tables read every row, shared or not, from the runs.csv of the point that ran it.
inline constexpr const char* kRunsFile = "runs.csv";

/// The own state of any point of the folder by id (a point of the sweep, or one outside it that a
/// run is shared from).
using StateOf = std::function<const PointState&(const std::string& id)>;

/// Where a run of a point is: the point whose folder holds it (following "shared from" through
/// at most 16 points), or why it cannot be read (`status` that point's state).
struct RunSource {
  std::string point;
  const Json* record = nullptr;  // the holder's point.json
  std::string status = "complete";
  std::string problem;
};
RunSource findRun(const std::string& id, const Json& record, const Json& run,
                  const StateOf& state_of);

/// Gives every point whose own folder is complete the state of the runs it shares: a source that
/// is damaged, failed or pending makes it damaged, failed or pending too, with a problem naming
/// the source (never published). A source outside `ids` (another sweep's point) that is not
/// complete makes the point's own state damaged: it is re-run. `states[i]` is the own state of
/// the point ids[i] on entry.
void resolveShared(const std::vector<std::string>& ids, std::vector<PointState>& states,
                   const StateOf& outside);

/// A claim on a point: claims/<id>.claim, created exclusively (O_CREAT | O_EXCL) with its owner's
/// host and pid. Its modification time is the owner's heartbeat (touched every couple of
/// seconds while the point runs); a claim is stale when its heartbeat is older than
/// kClaimStaleSeconds or its owner is a process of this host that no longer exists, and a stale
/// claim is taken over (renamed away, then created anew: one process wins). Returns whether this
/// process now holds the claim.
inline constexpr double kClaimStaleSeconds = 60.0;
bool claimPoint(const std::filesystem::path& dir, const std::string& id, const std::string& host,
                long pid);
/// Touches the claim's heartbeat.
void heartbeat(const std::filesystem::path& dir, const std::string& id);
/// Removes the claim (after the point completed, failed or was interrupted).
void releasePoint(const std::filesystem::path& dir, const std::string& id);

/// The manifest from its header (everything but the points), the points and their states.
Json manifest(const Json& header, const Json& points, const std::vector<PointState>& states);

}  // namespace octane::experiments::sweep_folder
