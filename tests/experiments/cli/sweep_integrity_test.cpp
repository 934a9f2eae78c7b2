// The sweep folder's integrity and sharing (docs/reliability.md, "Sweep folders"): a damaged
// point is found (by `octane sweep verify`, by a resume, by a merge), named with the file and
// what is wrong, re-run and never published; two sweeps on one folder run every point once.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config_files.hpp"
#include "octane/experiments/harness/files.hpp"
#include "run_octane.hpp"

namespace {

namespace fs = std::filesystem;
using octane::experiments::parseCsv;
using octane::experiments::test::kSmallConfig;
using octane::experiments::test::q;
using octane::experiments::test::readFile;
using octane::experiments::test::Result;
using octane::experiments::test::runOctane;
using octane::experiments::test::TempDir;
using octane::experiments::test::withoutTimes;

/// kSmallConfig swept over the mass: `n` points.
std::string massSweep(int n, double duration = 1.0) {
  std::string values;
  for (int i = 0; i < n; ++i) values += (i ? ", " : "") + std::to_string(1.0 + i);
  std::string text = octane::experiments::test::replaced(kSmallConfig, "duration = 1.0",
                                                         "duration = " + std::to_string(duration));
  return text + "\n[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [" + values + "]\n";
}

std::vector<std::string> pointIds(const fs::path& dir) {
  std::vector<std::string> ids;
  const nlohmann::json manifest = nlohmann::json::parse(readFile(dir / "sweep.json"));
  for (const auto& p : manifest["points"]) {
    ids.push_back(p["id"]);
  }
  return ids;
}

void truncate(const fs::path& file, std::size_t keep) {
  const std::string text = readFile(file);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text.substr(0, keep);
}

TEST(SweepIntegrity, DamageIsNamedByVerifyReRunAndNeverPublished) {
  TempDir dir("sweep_integrity");
  const auto config = dir.write("mass.toml", massSweep(4));
  const auto out = dir.path() / "out";
  ASSERT_EQ(runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(out)).exit_code, 0);
  const auto table = withoutTimes(out / "table.csv");
  ASSERT_EQ(table.size(), 9u);
  const Result clean = runOctane(dir, "sweep verify " + q(out));
  EXPECT_EQ(clean.exit_code, 0) << clean.out << clean.err;
  EXPECT_NE(clean.out.find("Every complete point matches its file list"), std::string::npos);

  // Three kinds of damage: a table cut short, a trajectory cut in half, a point.json cut short;
  // and the manifest deleted.
  const auto ids = pointIds(out);
  ASSERT_EQ(ids.size(), 4u);
  const fs::path points = out / "points";
  truncate(points / ids[0] / "small" / "comparison.csv", 40);
  const fs::path trajectory = points / ids[1] / "small" / "LQR_soft" / "trajectory.csv";
  truncate(trajectory, fs::file_size(trajectory) / 2);
  truncate(points / ids[2] / "point.json", 30);
  // The same size, other bytes: only the SHA-256 tells.
  const fs::path times = points / ids[3] / "small" / "LQR_stiff" / "trajectory.csv";
  std::string text = readFile(times);
  text[text.size() / 2] = text[text.size() / 2] == '1' ? '2' : '1';
  std::ofstream(times, std::ios::binary | std::ios::trunc) << text;

  const Result damaged = runOctane(dir, "sweep verify " + q(out));
  EXPECT_EQ(damaged.exit_code, 5) << damaged.out;
  EXPECT_NE(damaged.out.find("4 damaged"), std::string::npos) << damaged.out;
  for (const std::string& needle : std::vector<std::string>{
           "point " + ids[0] + ": ", "comparison.csv: 40 bytes, point.json lists",
           "trajectory.csv: ", "point.json: not valid JSON", "SHA-256 differs"}) {
    EXPECT_NE(damaged.out.find(needle), std::string::npos) << needle << " in\n" << damaged.out;
  }
  // merge publishes none of them: only the header is left, and it says why (exit 4).
  const Result merged = runOctane(dir, "sweep merge " + q(out));
  EXPECT_EQ(merged.exit_code, 4) << merged.out;
  EXPECT_EQ(withoutTimes(out / "table.csv").size(), 1u);

  // A re-run, with sweep.json gone too, re-runs exactly the damaged points and gives the table
  // of the first run.
  fs::remove(out / "sweep.json");
  const Result rerun = runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(out));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("4 complete, 0 failed, 0 pending; 4 ran here"), std::string::npos)
      << rerun.out;
  EXPECT_EQ(withoutTimes(out / "table.csv"), table);
  EXPECT_EQ(runOctane(dir, "sweep verify " + q(out)).exit_code, 0);
  // Nothing is re-run when nothing is damaged.
  const Result again = runOctane(dir, "sweep " + q(config) + " -q -o " + q(out));
  EXPECT_EQ(again.out.find("ran here"), std::string::npos) << again.out;
}

TEST(SweepIntegrity, TwoSweepsOnOneFolderRunEveryPointOnce) {
  TempDir dir("sweep_shared");
  const auto config = dir.write("mass.toml", massSweep(8, 3.0));
  const auto out = dir.path() / "out";
  const auto a = dir.path() / "a.txt";
  const auto b = dir.path() / "b.txt";
  const std::string sweep =
      std::string("'") + OCTANE_CLI + "' sweep " + q(config) + " --jobs 2 -q -o " + q(out);
  const std::string both =
      "(" + sweep + " >" + q(a) + " 2>&1 & " + sweep + " >" + q(b) + " 2>&1; wait)";
  ASSERT_EQ(std::system(both.c_str()), 0) << readFile(a) << readFile(b);
  const std::regex ran("; ([0-9]+) ran here");
  std::size_t total = 0;
  for (const fs::path& log : {a, b}) {
    const std::string text = readFile(log);
    std::smatch m;
    if (std::regex_search(text, m, ran)) total += std::stoul(m[1]);
    EXPECT_EQ(text.find("failed:"), std::string::npos) << text;
  }
  EXPECT_EQ(total, 8u) << readFile(a) << "\n" << readFile(b);  // every point once, by one of them
  EXPECT_EQ(withoutTimes(out / "table.csv").size(), 17u);
  EXPECT_EQ(runOctane(dir, "sweep verify " + q(out)).exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "failed") && !fs::is_empty(out / "failed"));
  // No claim is left behind.
  EXPECT_TRUE(!fs::exists(out / "claims") || fs::is_empty(out / "claims"));
}

}  // namespace
