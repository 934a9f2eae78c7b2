// Replaying dumped QPs (experiments/records replay.hpp): an infeasible QP replays to the same
// status and names its constraint, a feasible one to the same solution on every backend, and a
// real closed loop (a cart-pole whose state bound cannot be met) dumps the failure it falls back
// on.
#include "octane/experiments/records/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "../../solvers/qp/random_qp.hpp"
#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"

namespace octane::experiments {
namespace {

using test::TempDir;

QpDump dumpOf(const solvers::LtvQp& qp, const solvers::QpSettings& settings,
              const solvers::QpResult& result) {
  solvers::QpSolveRecord r;
  r.controller = "test";
  r.backend = "riccati_ipm";
  r.qp = &qp;
  r.settings = &settings;
  r.result = &result;
  return readQpDump(qpDumpJson(r, {}).dump(), "test.json");
}

// x_{k+1} = x_k + u_k with |u| <= 1 from x_0 = 0, but x_k >= 5 at every stage: no point is
// feasible, and the certificate involves the state bound and the input bound.
solvers::LtvQp infeasibleQp() {
  solvers::LtvQpDimensions d;
  d.N = 4;
  d.nx = 1;
  d.nu = 1;
  d.state_bounds = true;
  solvers::LtvQp qp(d);
  qp.setDynamics(Matrix::Identity(1, 1), Matrix::Identity(1, 1), Vector::Zero(1));
  qp.setStageCost(Matrix::Identity(1, 1), Matrix::Zero(1, 1), Matrix::Identity(1, 1));
  qp.setInputBounds(Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  for (int k = 0; k < d.N; ++k) qp.stage(k).x_lb[0] = 5.0;
  qp.terminal().x_lb[0] = 5.0;
  qp.terminal().Q = Matrix::Identity(1, 1);
  qp.state_names = {"position"};
  qp.input_names = {"push"};
  return qp;
}

TEST(Replay, AnInfeasibleQpReplaysInfeasibleOnEveryBackendAndNamesItsRow) {
  const solvers::LtvQp qp = infeasibleQp();
  solvers::QpSettings settings;
  solvers::RiccatiIpmSolver solver(qp.dims(), settings);
  solvers::QpResult result;
  solver.solve(qp, result);
  ASSERT_EQ(result.status, SolveStatus::Infeasible);
  const QpDump dump = dumpOf(qp, settings, result);
  for (ReplayBackend b : {ReplayBackend::Riccati, ReplayBackend::SparseKkt, ReplayBackend::Ipopt,
                          ReplayBackend::Nlopt}) {
    const ReplayReport report = replayQp(dump, b);
    EXPECT_EQ(report.status, SolveStatus::Infeasible)
        << toString(b) << ": " << report.solver_status;
    // The certificate (or the NLP's worst row) names a row by its name, not an index.
    EXPECT_TRUE(report.worst_row.find("'position'") != std::string::npos ||
                report.worst_row.find("'push'") != std::string::npos)
        << report.worst_row;
    const std::string text = report.text(dump);
    EXPECT_NE(text.find("infeasible: "), std::string::npos) << text;
  }
}

TEST(Replay, AFeasibleQpReplaysToTheRecordedSolutionOnEveryBackend) {
  for (unsigned seed : {1u, 2u, 3u}) {
    testing::RandomQpOptions o;
    o.seed = seed;
    o.ne = 1;
    o.nu = 3;
    o.u_bound = 0.5;
    const solvers::LtvQp qp = testing::randomQp(o);
    solvers::QpSettings settings;
    solvers::RiccatiIpmSolver solver(qp.dims(), settings);
    solvers::QpResult result;
    solver.solve(qp, result);
    ASSERT_EQ(result.status, SolveStatus::Success);
    const QpDump dump = dumpOf(qp, settings, result);
    const ReplayReport riccati = replayQp(dump, ReplayBackend::Riccati);
    EXPECT_EQ(riccati.status, SolveStatus::Success);
    EXPECT_EQ(riccati.max_difference, 0.0) << "same backend, same data, same settings";
    EXPECT_EQ(riccati.iterations, result.iterations);
    const ReplayReport sparse = replayQp(dump, ReplayBackend::SparseKkt);
    EXPECT_EQ(sparse.status, SolveStatus::Success);
    EXPECT_LT(sparse.max_difference, 1e-6) << "seed " << seed;
    EXPECT_NEAR(sparse.objective, result.objective, 1e-6 * (1.0 + std::abs(result.objective)));
    for (ReplayBackend b : {ReplayBackend::Ipopt, ReplayBackend::Nlopt}) {
      const ReplayReport nlp = replayQp(dump, b);
      EXPECT_EQ(nlp.status, SolveStatus::Success) << toString(b) << ": " << nlp.solver_status;
      EXPECT_LT(nlp.max_difference, 1e-5) << toString(b) << ", seed " << seed;
      EXPECT_NEAR(nlp.objective, result.objective, 1e-6 * (1.0 + std::abs(result.objective)))
          << toString(b);
    }
  }
}

TEST(Replay, BackendNamesAreChecked) {
  EXPECT_EQ(parseReplayBackend("riccati"), ReplayBackend::Riccati);
  EXPECT_EQ(parseReplayBackend("sparse-kkt"), ReplayBackend::SparseKkt);
  EXPECT_EQ(parseReplayBackend("ipopt"), ReplayBackend::Ipopt);
  EXPECT_EQ(parseReplayBackend("nlopt"), ReplayBackend::Nlopt);
  try {
    parseReplayBackend("simplex");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--solver"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("simplex"), std::string::npos);
  }
}

TEST(Replay, AClosedLoopFailureIsDumpedNamedAndReplayed) {
  TempDir dir("replay_closed_loop");
  Experiment e = loadExperiment(dir.write("infeasible.toml", test::kInfeasibleCartPoleConfig),
                                builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.records.size(), 1u);
  const RunRecord& record = out.records[0];
  ASSERT_EQ(record.stats[0].status, SolveStatus::Fallback);
  const std::string detail(record.stats[0].detailText());
  EXPECT_NE(detail.find("infeasible"), std::string::npos) << detail;
  EXPECT_NE(detail.find("'cart position'"), std::string::npos) << detail;

  const auto dumps = out.directory / "NMPC_bound" / "dumps";
  ASSERT_TRUE(std::filesystem::exists(dumps / "sample_0.json"));
  EXPECT_TRUE(std::filesystem::exists(dumps / "sample_2.json"));
  EXPECT_FALSE(std::filesystem::exists(dumps / "sample_3.json"));  // max_files = 3
  const std::string trajectory = test::readFile(out.directory / "NMPC_bound" / "trajectory.csv");
  EXPECT_NE(trajectory.find("'cart position'"), std::string::npos);

  const QpDump dump = readQpDumpFile(dumps / "sample_0.json");
  EXPECT_EQ(dump.controller, "NMPC bound");
  EXPECT_EQ(dump.status, SolveStatus::Infeasible);
  EXPECT_EQ(dump.detail, detail);
  EXPECT_EQ(dump.qp.x0()[0], 0.5);
  EXPECT_EQ(dump.experiment["name"], "infeasible_cartpole");
  for (ReplayBackend b : {ReplayBackend::Riccati, ReplayBackend::SparseKkt}) {
    const ReplayReport report = replayQp(dump, b);
    EXPECT_EQ(report.status, SolveStatus::Infeasible) << toString(b);
  }
}

TEST(Replay, AClosedLoopNlpFailureIsDumpedAndReplaysToTheSameOutcome) {
  TempDir dir("replay_nlp");
  Experiment e =
      loadExperiment(dir.write("capped.toml", test::kCappedDmsCartPoleConfig), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.records.size(), 1u);
  const RunRecord& record = out.records[0];
  ASSERT_EQ(record.stats[0].status, SolveStatus::MaxIterations);
  const auto dumps = out.directory / "DMS_capped" / "dumps";
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(std::filesystem::exists(dumps / ("sample_" + std::to_string(k) + ".json"))) << k;
  }

  const ExperimentRegistry registry = builtinRegistry();
  for (int k : {0, 1}) {  // the cold first sample and a warm-started one
    std::string format;
    const nlohmann::json doc =
        readDumpDocument(dumps / ("sample_" + std::to_string(k) + ".json"), format);
    ASSERT_EQ(format, kNlpDumpFormat);
    const NlpDump dump = readNlpDump(doc, "sample.json");
    EXPECT_EQ(dump.controller, "DMS capped");
    EXPECT_EQ(dump.sample, k);
    EXPECT_EQ(dump.input.warm, k == 1);
    EXPECT_EQ(dump.status, SolveStatus::MaxIterations);
    EXPECT_EQ(dump.iterations, 2);
    EXPECT_EQ(dump.solver, "ipopt");
    EXPECT_DOUBLE_EQ(dump.t, 0.05 * k);
    // The final iterate's worst constraint, by name.
    EXPECT_FALSE(dump.worst_violation.empty());
    EXPECT_EQ(dump.input.state[0], record.x(0, k));

    // The controller's own solver from the recorded start: the recorded solve, exactly.
    const NlpReplayReport same = replayNlp(dump, registry);
    EXPECT_EQ(same.status, SolveStatus::MaxIterations) << k;
    EXPECT_EQ(same.iterations, 2) << k;
    EXPECT_LE(same.max_difference, 1e-9) << k;
    EXPECT_EQ(same.bounds_difference, 0.0) << k;
    EXPECT_EQ(same.worst_violation, dump.worst_violation) << k;
    const std::string text = same.text(dump);
    EXPECT_NE(text.find("recorded (ipopt): max_iterations"), std::string::npos) << text;
    EXPECT_NE(text.find("worst constraint: "), std::string::npos) << text;

    // Ipopt with its own iteration budget converges on the same NLP; so does NLopt's SLSQP, to
    // the same optimum.
    const ReplayBackend ipopt = ReplayBackend::Ipopt, nlopt = ReplayBackend::Nlopt;
    const NlpReplayReport converged = replayNlp(dump, registry, &ipopt);
    EXPECT_EQ(converged.status, SolveStatus::Success) << k;
    EXPECT_LE(converged.constraint_violation, 1e-7) << k;
    const NlpReplayReport slsqp = replayNlp(dump, registry, &nlopt);
    EXPECT_EQ(slsqp.status, SolveStatus::Success) << k << " " << slsqp.solver_status;
    EXPECT_LE((slsqp.result.x - converged.result.x).cwiseAbs().maxCoeff(), 1e-4) << k;
    EXPECT_NEAR(slsqp.objective, converged.objective, 1e-6 * (1.0 + std::abs(converged.objective)));
  }
}

TEST(Replay, NlpReplayErrorsNameWhatIsWrong) {
  TempDir dir("replay_nlp_errors");
  Experiment e =
      loadExperiment(dir.write("capped.toml", test::kCappedDmsCartPoleConfig), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  std::string format;
  const nlohmann::json doc =
      readDumpDocument(out.directory / "DMS_capped" / "dumps" / "sample_0.json", format);
  const ExperimentRegistry registry = builtinRegistry();
  auto messageOf = [&](const nlohmann::json& d, const ReplayBackend* b = nullptr) {
    try {
      replayNlp(readNlpDump(d, "sample_0.json"), registry, b);
    } catch (const Error& err) {
      return std::string(err.what());
    }
    return std::string("(no error)");
  };
  const ReplayBackend riccati = ReplayBackend::Riccati;
  EXPECT_NE(messageOf(doc, &riccati).find("--solver"), std::string::npos);
  nlohmann::json no_toml = doc;
  no_toml["experiment"].erase("toml");
  EXPECT_NE(messageOf(no_toml).find("experiment.toml"), std::string::npos);
  nlohmann::json renamed = doc;
  renamed["controller"] = "other";
  EXPECT_NE(messageOf(renamed).find("no controller 'other'"), std::string::npos);
  nlohmann::json short_state = doc;
  short_state["state"].erase(short_state["state"].size() - 1);
  EXPECT_NE(messageOf(short_state).find("key 'state'"), std::string::npos);
  nlohmann::json wrong_format = doc;
  wrong_format["format"] = "octane-qp-dump";
  EXPECT_NE(messageOf(wrong_format).find("key 'format'"), std::string::npos);
}

TEST(Replay, DumpKeysAreValidated) {
  TempDir dir("replay_keys");
  const std::string base = test::kInfeasibleCartPoleConfig;
  auto messageFor = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    text.replace(text.find(from), from.size(), to);
    try {
      loadExperiment(dir.write("bad.toml", text), builtinRegistry());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(messageFor("max_files = 3", "max_files = -1").find("dump.max_files"),
            std::string::npos);
  EXPECT_NE(messageFor("max_files = 3", "every = -2").find("dump.every"), std::string::npos);
  EXPECT_NE(messageFor("max_files = 3", "samples = [1.5]").find("dump.samples"), std::string::npos);
  EXPECT_NE(messageFor("max_files = 3", "failures = 1").find("dump.failures"), std::string::npos);
  EXPECT_NE(messageFor("max_files = 3", "sample = 1").find("dump.sample"), std::string::npos);
}

}  // namespace
}  // namespace octane::experiments
