// The `urdf` model type of experiment files: the shipped arm point-to-point comparison
// (shortened), which must reach the goal with every controller while the effort limits bind, and
// the errors of a [model] table that names a missing file or a joint the URDF lacks.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "config_files.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/models/urdf/urdf_model.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using octane::testing::messageOf;
using test::replaced;
using test::TempDir;

std::string shippedConfig(const std::string& name) {
  std::ifstream in(std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments" / "configs" / name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Vector jsonVector(const nlohmann::json& j) {
  Vector v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  return v;
}

TEST(UrdfExperiment, ArmPointToPointReachesTheGoalWithTheEffortLimitsBinding) {
  TempDir dir("arm_p2p");
  // The shipped file with both NMPCs predicting 0.24 s instead of 0.5 s (half the time).
  std::string text = shippedConfig("arm_point_to_point.toml");
  text = replaced(text, "horizon = 25 ", "horizon = 12 ");
  text = replaced(text, "horizon = 25 ", "horizon = 12 ");
  Experiment e = loadExperiment(dir.write("arm_point_to_point.toml", text), builtinRegistry());
  ASSERT_EQ(e.model.model->nx(), 14);
  // The reference input is the goal's holding torque, so LQR about the goal has no offset.
  const auto& model = dynamic_cast<const models::urdf::UrdfModel&>(*e.model.model);
  const Vector goal = jsonVector(e.config["reference"]["x"]);
  const Vector u_goal = jsonVector(e.config["reference"]["u"]);
  EXPECT_LT((model.gravityForces(goal.head(7)) - u_goal).cwiseAbs().maxCoeff(), 1e-9);
  const Vector x0 = jsonVector(e.config["experiment"]["x0"]);
  const double initial_error = (x0 - goal).norm();

  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.metrics.size(), 3u);
  std::map<std::string, std::map<std::string, double>> m;
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) m[r.name][v.key] = v.value;
  }
  for (const char* name : {"LQR", "qLPV-NMPC", "DMS-Ipopt"}) {
    const auto& r = m.at(name);
    EXPECT_EQ(r.at("failures"), 0.0) << name;
    EXPECT_EQ(r.at("bound_violations"), 0.0) << name;
    // The shoulder and elbow pitch limits (300 N m) bind (Ipopt's to its barrier tolerance).
    EXPECT_NEAR(r.at("u_peak.shoulder_pitch torque"), 300.0, 1e-4) << name;
    EXPECT_NEAR(r.at("u_peak.elbow_pitch torque"), 300.0, 1e-4) << name;
    // At the goal at the end, from 1.6 away.
    EXPECT_LT(r.at("e_norm_final"), 5e-3 * initial_error) << name;
  }
  // The converged qLPV-NMPC (scheduling at the stage start) and DMS solve the same discrete
  // problem, and both track better than the clipped LQR.
  const double dms = m.at("DMS-Ipopt").at("e_norm_rms");
  EXPECT_NEAR(m.at("qLPV-NMPC").at("e_norm_rms"), dms, 1e-5 * dms);
  EXPECT_LT(dms, 0.8 * m.at("LQR").at("e_norm_rms"));
}

constexpr const char* kSmall = R"(
[experiment]
name = "two_link"
duration = 0.1
dt = 0.05

[model]
type = "urdf"
file = "two_link_arm.urdf"
gravity = [0.0, 0.0, 0.0]      # x = 0 is then an equilibrium for the LQR

[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [1.0, 1.0, 1.0, 1.0]
r = [1.0, 1.0]
)";

TEST(UrdfExperiment, ModelTableKeysAndErrors) {
  TempDir dir("urdf_type");
  {
    const Experiment e = loadExperiment(dir.write("ok.toml", kSmall), builtinRegistry());
    EXPECT_EQ(e.model.model->nx(), 4);
    EXPECT_EQ(e.model.input_upper, Eigen::Vector2d(60.0, 30.0));
    EXPECT_TRUE(static_cast<bool>(e.model.saturate));
  }
  {
    const std::string text =
        replaced(replaced(kSmall, "file = \"two_link_arm.urdf\"",
                          "file = \"mini_ssrms.urdf\"\njoints = [\"elbow_pitch\"]"),
                 "q = [1.0, 1.0, 1.0, 1.0]", "q = [1.0, 1.0]");
    const Experiment e = loadExperiment(
        dir.write("subset.toml", replaced(text, "r = [1.0, 1.0]", "r = [1.0]")), builtinRegistry());
    EXPECT_EQ(e.model.model->nx(), 2);
    EXPECT_EQ(e.model.model->inputNames()[0], "elbow_pitch torque");
  }
  const std::string unknown = messageOf([&] {
    loadExperiment(dir.write("bad_joint.toml", replaced(kSmall, "file = \"two_link_arm.urdf\"",
                                                        "file = \"two_link_arm.urdf\"\n"
                                                        "joints = [\"wrist\"]")),
                   builtinRegistry());
  });
  for (const char* w :
       {"bad_joint.toml", "joints", "'wrist'", "two_link_arm.urdf", "shoulder, elbow"}) {
    EXPECT_NE(unknown.find(w), std::string::npos) << w << " in: " << unknown;
  }
  const std::string missing = messageOf([&] {
    loadExperiment(
        dir.write("bad_file.toml", replaced(kSmall, "two_link_arm.urdf", "nothing.urdf")),
        builtinRegistry());
  });
  for (const char* w : {"bad_file.toml", "file", "nothing.urdf", "not found"}) {
    EXPECT_NE(missing.find(w), std::string::npos) << w << " in: " << missing;
  }
  const std::string limits = messageOf([&] {
    loadExperiment(dir.write("limits.toml", replaced(kSmall, "file = \"two_link_arm.urdf\"",
                                                     "file = \"two_link_arm.urdf\"\n"
                                                     "input_upper = [1.0, 1.0]")),
                   builtinRegistry());
  });
  EXPECT_NE(limits.find("declares its own actuator limits"), std::string::npos) << limits;
}

TEST(UrdfExperiment, JointPositionAndVelocityLimitsBoundTheNmpcPredictions) {
  TempDir dir("urdf_state_limits");
  // A goal beyond the elbow's position limit (2.6 rad): the NMPC stops at the limit.
  std::string text =
      replaced(kSmall, "duration = 0.1", "duration = 3.0\nx0 = [0.0, 0.0, 0.0, 0.0]");
  text = replaced(text, "type = \"lqr\"\nname = \"LQR\"",
                  "type = \"qlpv_nmpc\"\nname = \"NMPC\"\nhorizon = 10");
  text = replaced(replaced(text, "q = [1.0, 1.0, 1.0, 1.0]", "q = [100.0, 100.0, 1.0, 1.0]"),
                  "r = [1.0, 1.0]", "r = [0.01, 0.01]");
  text += "[reference]\ntype = \"constant\"\nx = [0.0, 3.0, 0.0, 0.0]\n";
  const Experiment loaded = loadExperiment(dir.write("limited.toml", text), builtinRegistry());
  ASSERT_EQ(loaded.model.state_upper.size(), 4);
  EXPECT_DOUBLE_EQ(loaded.model.state_upper[1], 2.6);   // elbow position
  EXPECT_DOUBLE_EQ(loaded.model.state_lower[3], -3.0);  // elbow rate
  Experiment e = loadExperiment(dir.write("limited.toml", text), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  const RunRecord& r = out.records.front();
  // The bounds hold at the nodes of the NMPC's RK4 prediction; the plant (CVODE) differs from
  // it by the integration error, a few 1e-3 here.
  EXPECT_GT(r.x.row(1).maxCoeff(), 2.5);             // it goes as far as it may
  EXPECT_LT(r.x.row(1).maxCoeff(), 2.6 + 1e-2);      // and no further
  EXPECT_GT(r.x.row(3).cwiseAbs().maxCoeff(), 2.9);  // the rate limit (3 rad/s) binds too
  EXPECT_LT(r.x.row(3).cwiseAbs().maxCoeff(), 3.0 + 1e-2);
  // A bound given in the file is intersected with the model's limits.
  const std::string tighter = replaced(text, "r = [0.01, 0.01]\n",
                                       "r = [0.01, 0.01]\n[controllers.bounds]\n"
                                       "state_upper = [inf, 2.0, inf, inf]\n");
  Experiment t = loadExperiment(dir.write("tighter.toml", tighter), builtinRegistry());
  const ExperimentOutput tight = runExperiment(t, dir.path() / "results_tight");
  EXPECT_LT(tight.records.front().x.row(1).maxCoeff(), 2.0 + 1e-2);
  EXPECT_GT(tight.records.front().x.row(1).maxCoeff(), 1.9);
}

}  // namespace
}  // namespace octane::experiments
