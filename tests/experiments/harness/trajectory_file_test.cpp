// recordedStateAt (octane/experiments/trajectory_file.hpp): the state a trajectory.csv records at
// a time, from a file octane run wrote and from hand-made ones, and every malformed file named.
#include "octane/experiments/harness/trajectory_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "config_files.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using test::TempDir;

TEST(TrajectoryFile, ReadsTheStateOfTheNearestRowWithinAMicrosecond) {
  TempDir dir("trajectory_file");
  const auto file = dir.write("t.csv",
                              "# a comment\n"
                              "t,a,b,a_ref,status\n"
                              "0,1.5,-2,0,success\n"
                              "0.01,1.25,-2.5,0,success\n"
                              "# another\n"
                              "0.02,1,-3,0,success\n");
  const Vector x = recordedStateAt(file, 0.0100000001, 2);
  EXPECT_EQ(x(0), 1.25);
  EXPECT_EQ(x(1), -2.5);
  EXPECT_EQ(recordedStateAt(file, 0.02, 2)(1), -3.0);
  const std::string far = testing::messageOf([&] { (void)recordedStateAt(file, 0.015, 2); });
  EXPECT_NE(far.find("has no row at t = 0.015"), std::string::npos) << far;
}

TEST(TrajectoryFile, MalformedFilesAreNamedWithTheLine) {
  TempDir dir("trajectory_file_bad");
  auto message = [&](const std::string& text, int nx) {
    const auto file = dir.write("bad.csv", text);
    return testing::messageOf([&] { (void)recordedStateAt(file, 0.0, nx); });
  };
  EXPECT_NE(message("t,a,b\n0,1\n", 2).find("bad.csv' line 2: expected t and 2 states, got 2"),
            std::string::npos);
  EXPECT_NE(message("t,a\n0,x\n", 1)
                .find("line 2: expected numbers in the time and state "
                      "columns, got 'x'"),
            std::string::npos);
  EXPECT_NE(message("t,a\n", 1).find("has no row at t = 0"), std::string::npos);
  EXPECT_NE(testing::messageOf([&] {
              (void)recordedStateAt(dir.path() / "none.csv", 0.0, 1);
            }).find("none.csv': cannot open"),
            std::string::npos);
  EXPECT_NE(message("t,a\n0,1\n", 0).find("expected nx >= 1"), std::string::npos);
}

// The file octane run writes: the state at the last sample of a short double-integrator run.
TEST(TrajectoryFile, ReadsWhatARunRecorded) {
  TempDir dir("trajectory_file_run");
  Experiment e = loadExperiment(dir.write("run.toml", R"(
[experiment]
name = "di"
duration = 0.1
dt = 0.01
x0 = [1.0, 0.0]
[model]
type = "double_integrator"
[reference]
type = "constant"
x = [0.0, 0.0]
u = [0.0]
[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [1.0, 1.0]
r = [1.0]
)"),
                                builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  const RunRecord& r = out.records.front();
  const Vector x = recordedStateAt(out.directory / "LQR" / "trajectory.csv", 0.1, 2);
  EXPECT_NEAR(x(0), r.x(0, r.x.cols() - 1), 1e-15);
  EXPECT_NEAR(x(1), r.x(1, r.x.cols() - 1), 1e-15);
}

}  // namespace
}  // namespace octane::experiments
