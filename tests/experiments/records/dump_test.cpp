// Problem dumps (experiments/records dump.hpp): exact round trip of every field, clear errors for
// malformed files, and the writer's choice of samples.
#include "octane/experiments/records/dump.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "../../solvers/qp/random_qp.hpp"
#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"

namespace octane::experiments {
namespace {

using nlohmann::json;
using test::TempDir;

// Every entry equal as a double (NaN equal to NaN), not merely close.
bool sameBits(const Matrix& a, const Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      if (!(a(i, j) == b(i, j)) && !(std::isnan(a(i, j)) && std::isnan(b(i, j)))) return false;
    }
  }
  return true;
}

struct Solved {
  solvers::LtvQp qp;
  solvers::QpSettings settings;
  solvers::QpResult result;
};

Solved solvedRandomQp(unsigned seed) {
  testing::RandomQpOptions o;
  o.ne = 1;
  o.nu = 3;
  o.u_bound = 0.5;
  o.seed = seed;
  Solved s{testing::randomQp(o), {}, {}};
  s.qp.state_names = {"p", "v", "w", "z"};
  s.qp.input_names = {"force", "torque", "lift"};
  s.qp.row_names = {"row a", "row b"};
  s.qp.terminal_row_names = {"end"};
  s.qp.equality_names = {"tie"};
  solvers::RiccatiIpmSolver solver(s.qp.dims(), s.settings);
  solver.solve(s.qp, s.result);
  // Values that a 15-digit text would not return exactly (set after the solve: only the round
  // trip is checked with them).
  s.qp.stage(0).q[0] = 0.1;
  s.qp.stage(0).r[0] = 1.0 / 3.0;
  s.qp.stage(1).c[0] = 4.9406564584124654e-324;  // the smallest denormal
  s.qp.stage(2).q[1] = -1.7976931348623157e308;
  return s;
}

solvers::QpSolveRecord recordOf(const Solved& s, std::string_view detail = "") {
  solvers::QpSolveRecord r;
  r.controller = "MPC one";
  r.sample = 17;
  r.t = 0.85;
  r.iteration = 2;
  r.warm_started = true;
  r.backend = "riccati_ipm";
  r.qp = &s.qp;
  r.settings = &s.settings;
  r.result = &s.result;
  r.detail = detail;
  return r;
}

TEST(QpDump, EveryFieldRoundTripsExactly) {
  const Solved s = solvedRandomQp(3);
  ASSERT_EQ(s.result.status, SolveStatus::Success);
  const std::string text = qpDumpJson(recordOf(s, "none"), {{"name", "demo"}}).dump();
  const QpDump d = readQpDump(text, "dump.json");
  EXPECT_EQ(d.controller, "MPC one");
  EXPECT_EQ(d.sample, 17);
  EXPECT_EQ(d.t, 0.85);
  EXPECT_EQ(d.qp_iteration, 2);
  EXPECT_TRUE(d.warm_started);
  EXPECT_EQ(d.backend, "riccati_ipm");
  EXPECT_EQ(d.detail, "none");
  EXPECT_EQ(d.experiment["name"], "demo");
  EXPECT_TRUE(d.build.contains("build"));
  ASSERT_TRUE(d.qp.dims() == s.qp.dims());
  EXPECT_EQ(d.qp.state_names, s.qp.state_names);
  EXPECT_EQ(d.qp.input_names, s.qp.input_names);
  EXPECT_EQ(d.qp.row_names, s.qp.row_names);
  EXPECT_EQ(d.qp.terminal_row_names, s.qp.terminal_row_names);
  EXPECT_EQ(d.qp.equality_names, s.qp.equality_names);
  EXPECT_TRUE(sameBits(d.qp.x0(), s.qp.x0()));
  for (int k = 0; k < s.qp.dims().N; ++k) {
    const auto& a = d.qp.stage(k);
    const auto& b = s.qp.stage(k);
    for (auto [x, y] : {std::pair{&a.A, &b.A},
                        {&a.B, &b.B},
                        {&a.Q, &b.Q},
                        {&a.S, &b.S},
                        {&a.R, &b.R},
                        {&a.Cz, &b.Cz},
                        {&a.Dz, &b.Dz},
                        {&a.W, &b.W},
                        {&a.G, &b.G},
                        {&a.H, &b.H},
                        {&a.E, &b.E},
                        {&a.F, &b.F}}) {
      EXPECT_TRUE(sameBits(*x, *y)) << "stage " << k;
    }
    for (auto [x, y] : {std::pair{&a.c, &b.c},
                        {&a.q, &b.q},
                        {&a.r, &b.r},
                        {&a.ez, &b.ez},
                        {&a.z_ref, &b.z_ref},
                        {&a.u_lb, &b.u_lb},
                        {&a.u_ub, &b.u_ub},
                        {&a.x_lb, &b.x_lb},
                        {&a.x_ub, &b.x_ub},
                        {&a.d_lo, &b.d_lo},
                        {&a.d_hi, &b.d_hi},
                        {&a.f, &b.f}}) {
      EXPECT_TRUE(sameBits(*x, *y)) << "stage " << k;
    }
  }
  EXPECT_TRUE(std::isinf(d.qp.stage(0).u_lb[1]));  // the one-sided row stays one-sided
  EXPECT_EQ(d.qp.stage(1).c[0], 4.9406564584124654e-324);
  EXPECT_TRUE(sameBits(d.qp.terminal().Q, s.qp.terminal().Q));
  EXPECT_TRUE(sameBits(d.qp.terminal().G, s.qp.terminal().G));
  EXPECT_TRUE(sameBits(d.qp.terminal().d_hi, s.qp.terminal().d_hi));
  EXPECT_EQ(d.settings.tol_primal, s.settings.tol_primal);
  EXPECT_EQ(d.settings.max_iterations, s.settings.max_iterations);
  EXPECT_EQ(d.status, SolveStatus::Success);
  EXPECT_EQ(d.iterations, s.result.iterations);
  EXPECT_EQ(d.objective, s.result.objective);
  EXPECT_TRUE(sameBits(d.x, s.result.x));
  EXPECT_TRUE(sameBits(d.u, s.result.u));
}

TEST(QpDump, NonFiniteResultValuesRoundTrip) {
  Solved s = solvedRandomQp(4);
  s.result.x(0, 1) = std::numeric_limits<double>::quiet_NaN();
  s.result.u(0, 0) = -std::numeric_limits<double>::infinity();
  s.result.status = SolveStatus::NumericalError;
  const QpDump d = readQpDump(qpDumpJson(recordOf(s), {}).dump(), "d");
  EXPECT_TRUE(std::isnan(d.x(0, 1)));
  EXPECT_EQ(d.u(0, 0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.status, SolveStatus::NumericalError);
}

std::string messageOf(const json& doc) {
  try {
    readQpDump(doc, "bad.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(QpDump, MalformedDocumentsNameTheKey) {
  const Solved s = solvedRandomQp(5);
  const json good = qpDumpJson(recordOf(s), {});
  EXPECT_NO_THROW(readQpDump(good, "good.json"));
  auto with = [&](auto change) {
    json d = good;
    change(d);
    return messageOf(d);
  };
  EXPECT_NE(with([](json& d) { d["format"] = "other"; }).find("key 'format'"), std::string::npos);
  EXPECT_NE(with([](json& d) { d.erase("settings"); }).find("key 'settings'"), std::string::npos);
  EXPECT_NE(with([](json& d) { d["stages"][2]["A"]["data"].erase(0); }).find("stages[2].A.data"),
            std::string::npos);
  EXPECT_NE(with([](json& d) { d["stages"][1]["q"][0] = "text"; }).find("stages[1].q[0]"),
            std::string::npos);
  EXPECT_NE(with([](json& d) { d["dimensions"]["N"] = 100; }).find("key 'stages'"),
            std::string::npos);
  EXPECT_NE(with([](json& d) { d["dimensions"]["nx"] = 1e12; }).find("dimensions.nx"),
            std::string::npos);
  EXPECT_NE(with([](json& d) { d["settings"]["step_fraction"] = 2.0; }).find("step_fraction"),
            std::string::npos);
  EXPECT_NE(with([](json& d) { d["stages"][0]["A"]["data"][0] = "nan"; }).find("stage 0 A"),
            std::string::npos);  // a NaN in the problem is caught by LtvQp::validate
  EXPECT_NE(with([](json& d) { d["result"]["status"] = "fine"; }).find("result.status"),
            std::string::npos);
  EXPECT_NE(
      with([](json& d) { d["names"]["inputs"] = json::array({"only one"}); }).find("names.inputs"),
      std::string::npos);
  EXPECT_NE(with([](json& d) { d = json::array(); }).find("JSON object"), std::string::npos);
  try {
    readQpDump(std::string("{\"format\": "), "cut.json");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.json: not a JSON document"), std::string::npos);
  }
  EXPECT_THROW(readQpDumpFile("/nonexistent/dump.json"), Error);
}

TEST(DumpWriter, WantsTheChosenSamplesAndCapsTheFiles) {
  DumpSettings settings;
  settings.every = 5;
  settings.samples = {7};
  settings.max_files = 2;
  TempDir dir("dump_writer");
  DumpWriter writer(dir.path() / "dumps", settings, {{"name", "x"}});
  EXPECT_TRUE(writer.wantsSample(0));
  EXPECT_TRUE(writer.wantsSample(10));
  EXPECT_TRUE(writer.wantsSample(7));
  EXPECT_FALSE(writer.wantsSample(8));
  const Solved s = solvedRandomQp(6);
  solvers::QpSolveRecord r = recordOf(s);
  for (int k : {0, 5, 10}) {
    r.sample = k;
    writer.onQpSolve(r);
  }
  ASSERT_EQ(writer.files().size(), 2u);
  EXPECT_EQ(writer.skipped(), 1);
  EXPECT_EQ(writer.files()[1], dir.path() / "dumps" / "sample_5.json");
  EXPECT_EQ(readQpDumpFile(writer.files()[1]).sample, 5);

  DumpSettings off;
  off.failures = false;
  DumpWriter quiet(dir.path() / "quiet", off);
  solvers::QpResult failed = s.result;
  failed.status = SolveStatus::Infeasible;
  r.result = &failed;
  quiet.onQpSolve(r);  // a failure, but failures = false and the sample is not wanted
  EXPECT_TRUE(quiet.files().empty());

  // A folder that cannot be created (a file is in the way): counted and kept, never thrown.
  const auto file = dir.write("in_the_way", "x");
  DumpWriter blocked(file / "dumps", DumpSettings{});
  r.result = &s.result;
  blocked.onQpSolve(r);
  EXPECT_TRUE(blocked.files().empty());
  EXPECT_EQ(blocked.skipped(), 1);
  EXPECT_NE(blocked.error().find("in_the_way"), std::string::npos) << blocked.error();

  DumpSettings bad;
  bad.every = -1;
  EXPECT_THROW(bad.validate(), Error);
  bad.every = 0;
  bad.samples = {-3};
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace octane::experiments
