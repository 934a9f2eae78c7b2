#include "octane/experiments/harness/recorder.hpp"

#include <gtest/gtest.h>

#include "config_files.hpp"
#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

using test::readFile;
using test::TempDir;

RunRecord tinyRecord() {
  RunRecord r;
  r.controller = "tiny";
  r.state_names = {"p", "angle, rad"};
  r.input_names = {"force"};
  r.dt = 0.1;
  r.t = Vector(2);
  r.t << 0.0, 0.1;
  r.x = Matrix(2, 2);
  r.x << 1.0, 0.1, 0.0, -2.5;
  r.x_ref = Matrix::Zero(2, 2);
  r.u = Matrix::Constant(1, 1, 1.0 / 3.0);
  r.u_ref = Matrix::Zero(1, 1);
  r.stats.resize(1);
  r.stats[0].status = SolveStatus::MaxIterations;
  r.stats[0].iterations = 7;
  r.stats[0].residual = 1e-9;
  r.stats[0].timing.solver = 2e-6;
  r.stats[0].setDetail("infeasible: input 'force' upper bound, stage 3");
  r.compute_time = Vector::Constant(1, 5e-6);
  return r;
}

TEST(Recorder, TrajectoryCsvAtFullPrecisionWithQuotedHeaders) {
  TempDir dir("recorder");
  writeTrajectoryCsv(tinyRecord(), dir.path() / "sub" / "trajectory.csv");
  EXPECT_EQ(readFile(dir.path() / "sub" / "trajectory.csv"),
            "t,p,\"angle, rad\",p_ref,\"angle, rad_ref\",force,force_ref,status,iterations,"
            "residual,detail\n"
            "0,1,0,0,0,0.33333333333333331,0,max_iterations,7,1.0000000000000001e-09,"
            "\"infeasible: input 'force' upper bound, stage 3\"\n"
            "0.10000000000000001,0.10000000000000001,-2.5,0,0,,,,,,\n");
}

TEST(Recorder, DetailIsCutToItsBufferAndEmptyByDefault) {
  ControllerStats s;
  EXPECT_TRUE(s.detailText().empty());
  s.setDetail(std::string(500, 'x'));
  EXPECT_EQ(s.detailText().size(), ControllerStats::kDetailSize - 1);
  s.setDetail("short");
  EXPECT_EQ(s.detailText(), "short");
  const ControllerStats copy = s;  // a plain copy: no allocation, same text
  EXPECT_EQ(copy.detailText(), "short");
}

TEST(Recorder, ComputeTimesCsv) {
  TempDir dir("recorder");
  writeComputeTimesCsv(tinyRecord(), dir.path() / "times.csv");
  EXPECT_EQ(readFile(dir.path() / "times.csv"),
            "k,t,compute_time,model,derivatives,solver,integrator\n"
            "0,0,5.0000000000000004e-06,0,0,1.9999999999999999e-06,0\n");
}

TEST(Recorder, UnwritablePathIsAnError) {
  TempDir dir("recorder");
  const auto file = dir.write("plain_file", "x");
  EXPECT_THROW(writeTextFile(file / "below_a_file.txt", "text"), Error);
}

}  // namespace
}  // namespace octane::experiments
