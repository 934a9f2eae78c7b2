// The paper's scenario and its heavy-load variant, run from the experiment files that `make paper`
// runs (experiments/configs/paper.toml, heavy_load.toml), checked against what issue and paper
// claim: OCA and OCA-box track the load reference; OCA lowers the joint torques against LS; in
// the heavy-load case LS exceeds the actuator limits while OCA-box respects them and still tracks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>
#include <string>

#include "octane/core/error.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/rover/registry.hpp"
#include "octane/testing/error_message.hpp"

namespace {

namespace fs = std::filesystem;
using octane::experiments::ExperimentOutput;

// The registry of the `octane` program: the generic types and the paper's rover types.
const octane::experiments::ExperimentRegistry& registry() {
  static const octane::experiments::ExperimentRegistry r = [] {
    auto reg = octane::experiments::builtinRegistry();
    octane::experiments::addRoverTypes(reg);
    return reg;
  }();
  return r;
}

fs::path configPath(const std::string& name) {
  return fs::path(OCTANE_SOURCE_DIR) / "experiments" / "configs" / name;
}

// metric key -> value, per run name.
using Metrics = std::map<std::string, std::map<std::string, double>>;

Metrics run(const std::string& config, const fs::path& out_dir) {
  auto e = octane::experiments::loadExperiment(configPath(config), registry());
  const ExperimentOutput out = octane::experiments::runExperiment(e, out_dir);
  Metrics m;
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) m[r.name][v.key] = v.value;
  }
  return m;
}

// The table's printed precision (ComparisonTable prints 4 significant digits).
std::string printed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Every non-timing metric of every run against tests/experiments/rover/baselines/<name>.csv, the
// values before the rover's controllers moved onto the generic formulations: the redesign must
// not move a printed number.
void expectMatchesBaseline(const Metrics& m, const std::string& name) {
  const fs::path path = fs::path(OCTANE_SOURCE_DIR) / "tests" / "experiments" / "rover" /
                        "baselines" / (name + ".csv");
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::vector<std::string> header;
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    ASSERT_EQ(cells.size(), header.size()) << line;
    const std::string& run = cells[0];
    ASSERT_TRUE(m.count(run)) << name << ": run " << run << " is missing";
    for (std::size_t i = 1; i < cells.size(); ++i) {
      const double before = std::stod(cells[i]);
      const double after = m.at(run).at(header[i]);
      EXPECT_EQ(printed(after), printed(before))
          << name << ", " << run << ", " << header[i] << ": " << after << " vs " << before;
    }
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(m.size())) << name;
}

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("octane_paper_scenario_" + name);
  fs::remove_all(p);
  return p;
}

// Thresholds: 1 mm and 2 mrad are 0.1% of the 1 m move and of the 0.35 rad rotation; the
// impedance law's own transient at the start of the move is well below that (docs/paper.md).
constexpr double kPositionRms = 1e-3;   // m
constexpr double kPositionPeak = 2e-3;  // m
constexpr double kAnglePeak = 2e-3;     // rad

TEST(PaperScenario, OcaVariantsTrackAndLowerTheJointTorques) {
  const fs::path dir = tempDir("paper");
  const Metrics m = run("paper.toml", dir);
  ASSERT_EQ(m.size(), 6u);
  expectMatchesBaseline(m, "paper");
  for (const char* name : {"OCA", "OCA-contact", "OCA-box", "NMPC", "NMPC-RTI"}) {
    const auto& r = m.at(name);
    EXPECT_LT(r.at("load_error_position_rms"), kPositionRms) << name;
    EXPECT_LT(r.at("load_error_position_peak"), kPositionPeak) << name;
    EXPECT_LT(r.at("load_error_angle_peak"), kAnglePeak) << name;
    EXPECT_EQ(r.at("failures"), 0.0) << name;
  }
  for (const auto& [name, r] : m) {
    EXPECT_EQ(r.at("limit_violations.joint"), 0.0) << name;
    EXPECT_EQ(r.at("limit_violations.wheel"), 0.0) << name;
    EXPECT_LT(r.at("closure_residual_peak"), 1e-8) << name;  // docs/system.md: drift below 1e-8
  }
  const auto& ls = m.at("LS");
  const auto& oca = m.at("OCA");
  // The paper's ordering on joint torques holds.
  EXPECT_LT(oca.at("tau_norm_rms.L"), 0.8 * ls.at("tau_norm_rms.L"));
  EXPECT_LT(oca.at("tau_norm_rms.R"), 0.8 * ls.at("tau_norm_rms.R"));
  // ... but not on contact moments: LS's split has none, OCA buys lower torques with an internal
  // wrench (docs/paper.md explains why no allocation can undercut LS there).
  EXPECT_GT(oca.at("contact_moment_rms.L"), ls.at("contact_moment_rms.L"));
  EXPECT_LT(ls.at("squeeze_force_rms.L"), 1e-3);
  // At the paper's limits no bound is active: OCA-box equals OCA.
  EXPECT_NEAR(m.at("OCA-box").at("tau_norm_rms.L"), oca.at("tau_norm_rms.L"), 1e-6);
  // The qLPV-NMPC tracks at least as well as OCA and its effort is OCA's to within 1%: with the
  // motion fixed by the tracking weight, the internal wrench is all it can choose, as OCA does
  // (docs/qlpv_mpc.md explains why it is not lower).
  for (const char* name : {"NMPC", "NMPC-RTI"}) {
    const auto& r = m.at(name);
    EXPECT_LE(r.at("load_error_position_rms"), oca.at("load_error_position_rms")) << name;
    EXPECT_NEAR(r.at("tau_norm_rms.L"), oca.at("tau_norm_rms.L"), 0.01 * oca.at("tau_norm_rms.L"))
        << name;
    EXPECT_LT(r.at("tau_norm_rms.L"), 0.8 * ls.at("tau_norm_rms.L")) << name;
  }
  // Every run folder has the derived signals next to the trajectory.
  for (const char* run_dir : {"LS", "OCA", "OCA-contact", "OCA-box", "NMPC", "NMPC-RTI"}) {
    EXPECT_TRUE(fs::exists(dir / "paper" / run_dir / "signals.csv")) << run_dir;
  }
  fs::remove_all(dir);
}

TEST(PaperScenario, HeavyLoadLsExceedsTheLimitsOcaBoxDoesNotAndTracks) {
  const fs::path dir = tempDir("heavy");
  const Metrics m = run("heavy_load.toml", dir);
  expectMatchesBaseline(m, "heavy_load");
  const auto& ls = m.at("LS");
  const auto& box = m.at("OCA-box");
  EXPECT_GT(ls.at("limit_violations.joint"), 0.0);
  EXPECT_GT(m.at("OCA").at("limit_violations.joint"), 0.0);  // unbounded OCA does too
  EXPECT_EQ(box.at("limit_violations.joint"), 0.0);
  EXPECT_EQ(box.at("limit_violations.wheel"), 0.0);
  EXPECT_EQ(box.at("failures"), 0.0);
  EXPECT_LT(box.at("load_error_position_rms"), kPositionRms);
  EXPECT_LT(box.at("load_error_position_peak"), kPositionPeak);
  EXPECT_LT(box.at("load_error_angle_peak"), kAnglePeak);
  // The qLPV-NMPC has the limits as bounds too.
  for (const char* name : {"NMPC", "NMPC-RTI"}) {
    const auto& r = m.at(name);
    EXPECT_EQ(r.at("limit_violations.joint"), 0.0) << name;
    EXPECT_EQ(r.at("limit_violations.wheel"), 0.0) << name;
    EXPECT_EQ(r.at("failures"), 0.0) << name;
    EXPECT_LT(r.at("load_error_position_peak"), kPositionPeak) << name;
  }
  // Saturated, LS no longer tracks.
  EXPECT_GT(ls.at("load_error_position_peak"), 10 * kPositionPeak);
  fs::remove_all(dir);
}

std::string loadErrorOf(const std::string& text) {
  const fs::path p = fs::temp_directory_path() / "octane_rover_bad.toml";
  std::ofstream(p) << text;
  return octane::testing::messageOf([&] { octane::experiments::loadExperiment(p, registry()); });
}

TEST(PaperScenario, BadRoverConfigsNameTheKey) {
  const std::string base = R"([experiment]
name = "bad"
duration = 0.1
[model]
type = "rover_system"
[reference]
type = "rover_load"
[[controllers]]
type = "rover_two_stage"
name = "x"
)";
  std::string msg = loadErrorOf(base + "allocator = \"oca_boxx\"\n");
  EXPECT_NE(msg.find("allocator"), std::string::npos) << msg;
  msg = loadErrorOf(base + "[controllers.weights]\njoint = [1, 1, 1]\n");
  EXPECT_NE(msg.find("joint"), std::string::npos) << msg;
  std::string nmpc = base;
  nmpc.replace(nmpc.find("rover_two_stage"), 15, "rover_qlpv_nmpc");
  msg = loadErrorOf(nmpc + "mode = \"fast\"\n");
  EXPECT_NE(msg.find("mode"), std::string::npos) << msg;
  msg = loadErrorOf(nmpc + "[controllers.weights_K]\nrover_position = -1.0\n");
  EXPECT_NE(msg.find("rover_position"), std::string::npos) << msg;
  msg = loadErrorOf(nmpc + "[controllers.qp]\ntry_unconstrained = 1\n");
  EXPECT_NE(msg.find("try_unconstrained"), std::string::npos) << msg;
  std::string dms = base;
  dms.replace(dms.find("rover_two_stage"), 15, "rover_dms");
  msg = loadErrorOf(dms + "hessian = \"newton\"\n");
  EXPECT_NE(msg.find("hessian"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gauss_newton"), std::string::npos) << msg;  // lists the choices
  std::string with_param = base;
  with_param.insert(with_param.find("[reference]"), "[model.parameters]\nload.mas = 3.0\n");
  msg = loadErrorOf(with_param);
  EXPECT_NE(msg.find("mas"), std::string::npos) << msg;
  std::string wrong_ref = base;
  wrong_ref.replace(wrong_ref.find("rover_load"), 10, "constant");
  msg = loadErrorOf(wrong_ref);
  EXPECT_NE(msg.find("rover_load"), std::string::npos) << msg;
}

// The DMS file is not run here (about 30 min), but it must load.
TEST(PaperScenario, DmsExperimentFileLoads) {
  const auto e = octane::experiments::loadExperiment(configPath("paper_dms.toml"), registry());
  EXPECT_EQ(e.controllers.size(), 3u);
}

}  // namespace
