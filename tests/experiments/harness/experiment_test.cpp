#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "config_files.hpp"
#include "octane/experiments/harness/build_info.hpp"
#include "octane/experiments/harness/recorder.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using test::kSmallConfig;
using test::readFile;
using test::replaced;
using test::TempDir;

TEST(Experiment, WritesEveryFileAndATableRowPerController) {
  TempDir dir("experiment");
  Experiment e = loadExperiment(dir.write("small.toml", kSmallConfig), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  EXPECT_EQ(out.directory, dir.path() / "results" / "small");
  ASSERT_EQ(out.files.size(), 2u * 3u + 4u);
  for (const auto& f : out.files) EXPECT_TRUE(std::filesystem::exists(f)) << f;
  EXPECT_TRUE(std::filesystem::exists(out.directory / "LQR_soft" / "trajectory.csv"));
  ASSERT_EQ(out.table.rows(), 2u);
  EXPECT_EQ(out.table.rowName(1), "LQR stiff");
  // The stiffer weighting pushes harder and converges faster.
  EXPECT_GT(out.metrics[1].inputs[0].peak, out.metrics[0].inputs[0].peak);
  EXPECT_LT(out.metrics[1].tracking[0].rms, out.metrics[0].tracking[0].rms);

  const std::string csv = readFile(out.directory / "LQR_soft" / "trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,position,velocity,position_ref,velocity_ref,force,force_ref,force_applied,status,"
            "iterations,residual,detail");
  EXPECT_NE(csv.find("\n0,1,0,0,0,"), std::string::npos);
  const auto meta = nlohmann::json::parse(readFile(out.directory / "LQR_soft" / "metadata.json"));
  EXPECT_EQ(meta["octane"]["version"], buildInfo().octane_version);
  EXPECT_FALSE(meta["octane"]["git_revision"].get<std::string>().empty());
  EXPECT_EQ(meta["libraries"]["SUNDIALS"].get<std::string>().substr(0, 1), "6");
  EXPECT_FALSE(meta["build"]["compiler"].get<std::string>().empty());
  EXPECT_GE(meta["machine"]["cores"].get<int>(), 1);
  EXPECT_EQ(meta["config"]["experiment"]["name"], "small");
  EXPECT_EQ(meta["run"]["steps"], 100);
  EXPECT_TRUE(meta["metrics"].contains("u_rms.force"));
  EXPECT_EQ(readFile(out.directory / "comparison.md"), out.table.markdown());
  EXPECT_NE(readFile(out.directory / "comparison.tex").find("\\toprule"), std::string::npos);
}

TEST(Experiment, TrajectoryFilesAreByteIdenticalAcrossRuns) {
  TempDir dir("determinism");
  const auto config = dir.write("small.toml", kSmallConfig);
  Experiment first = loadExperiment(config, builtinRegistry());
  Experiment second = loadExperiment(config, builtinRegistry());
  const auto a = runExperiment(first, dir.path() / "a");
  const auto b = runExperiment(second, dir.path() / "b");
  for (const char* run : {"LQR_soft", "LQR_stiff"}) {
    const std::string ta = readFile(a.directory / run / "trajectory.csv");
    const std::string tb = readFile(b.directory / run / "trajectory.csv");
    EXPECT_GT(ta.size(), 1000u);
    EXPECT_TRUE(ta == tb) << run;
  }
  EXPECT_TRUE(readFile(a.directory / "comparison.csv").find("LQR soft") != std::string::npos);
}

/// Counts allocations between onStart and onFinish: exactly the control loop.
class LoopAllocations final : public RunObserver {
 public:
  void onStart(const std::string&, int) override { counter_.reset(); }
  void onFinish(const RunRecord&) override { allocations = counter_.allocations(); }
  long allocations = -1;

 private:
  octane::testing::AllocationCounter counter_;
};

TEST(Experiment, ProductionLoopWithCvodePlantAndLqrDoesNotAllocate) {
  TempDir dir("alloc");
  Experiment e = loadExperiment(dir.write("small.toml", kSmallConfig), builtinRegistry());
  SimulatedPlant plant(*e.model.model, e.plant);
  ClosedLoopRunner runner(plant, *e.controllers[0], *e.reference,
                          {e.settings.duration, e.settings.dt, e.settings.x0});
  LoopAllocations loop;
  runner.run(&loop);
  EXPECT_EQ(loop.allocations, 0);
}

TEST(Experiment, CartPoleLqrStabilisesFromAnOffset) {
  Experiment e = loadExperiment(
      std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments" / "configs" / "cartpole_lqr.toml",
      builtinRegistry());
  EXPECT_EQ(e.model.model->name(), models::CartPole().name());
  ASSERT_EQ(e.controllers.size(), 2u);
  TempDir dir("cartpole");
  const auto out = runExperiment(e, dir.path());
  for (const auto& r : out.records) {
    const auto last = r.x.col(r.x.cols() - 1);
    EXPECT_LT(std::abs(last[0]), 0.05) << r.controller;                // cart position [m]
    EXPECT_LT(std::abs(last[1]), 0.01) << r.controller;                // pole angle [rad]
    EXPECT_LT(r.x.row(1).cwiseAbs().maxCoeff(), 0.5) << r.controller;  // never falls
  }
  for (const auto& m : out.metrics) EXPECT_EQ(m.failures, 0);
}

// What a layer above the harness adds to every run comes in through a registered attachment:
// it reads its own table, sees each run begin and end in the run's folder, and its metadata and
// files join the run's. Without it the table is an unknown key (the harness knows no [dump]).
class CountingAttachment final : public RunAttachment {
 public:
  CountingAttachment(std::string label, std::vector<std::string>* log)
      : label_(std::move(label)), log_(log) {}
  SolveObserver* beginRun(const std::string& controller,
                          const std::filesystem::path& run_dir) override {
    log_->push_back("begin " + controller + " " + run_dir.filename().string());
    std::ofstream(run_dir / "note.txt") << label_;
    return nullptr;
  }
  std::vector<std::filesystem::path> endRun(nlohmann::json& run) override {
    log_->push_back("end");
    run["note"] = label_;
    return {"note.txt"};
  }

 private:
  std::string label_;
  std::vector<std::string>* log_;
};

TEST(Experiment, AttachmentsReadTheirTableAndJoinEveryRun) {
  TempDir dir("attachment");
  const std::string text = std::string(kSmallConfig) + "\n[note]\nlabel = \"hello\"\n";
  std::vector<std::string> log;
  ExperimentRegistry registry = builtinRegistry();
  registry.addAttachment("note", [&](ConfigNode& table, const AttachmentContext& context) {
    EXPECT_EQ(context.experiment, "small");
    EXPECT_NE(context.toml.find("label"), std::string::npos);
    return std::make_unique<CountingAttachment>(table.string("label", "none"), &log);
  });
  Experiment e = loadExperiment(dir.write("small.toml", text), registry);
  ASSERT_EQ(e.attachments.size(), 2u);  // [dump] (builtinRegistry) and [note]
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  EXPECT_EQ(log, (std::vector<std::string>{"begin LQR soft .partial-LQR_soft", "end",
                                           "begin LQR stiff .partial-LQR_stiff", "end"}));
  EXPECT_EQ(readFile(out.directory / "LQR_soft" / "note.txt"), "hello");
  const auto meta = nlohmann::json::parse(readFile(out.directory / "LQR_stiff" / "metadata.json"));
  EXPECT_EQ(meta["run"]["note"], "hello");
  EXPECT_NE(std::find(out.files.begin(), out.files.end(), out.directory / "LQR_soft" / "note.txt"),
            out.files.end());

  // A bad key of the attachment's table is reported with the file and key.
  const std::string bad = std::string(kSmallConfig) + "\n[note]\nlabel = 3\n";
  const std::string message = octane::testing::messageOf(
      [&] { (void)loadExperiment(dir.write("bad.toml", bad), registry); });
  EXPECT_NE(message.find("bad.toml"), std::string::npos) << message;
  EXPECT_NE(message.find("note.label"), std::string::npos) << message;

  // Without the records layer's attachment, [dump] is an unknown key.
  ExperimentRegistry plain;
  plain.addModel("double_integrator", *builtinRegistry().model("double_integrator"));
  plain.addReference("constant", *builtinRegistry().reference("constant"));
  plain.addController("lqr", *builtinRegistry().controller("lqr"));
  const std::string dumped = std::string(kSmallConfig) + "\n[dump]\nevery = 1\n";
  const std::string unknown = octane::testing::messageOf(
      [&] { (void)loadExperiment(dir.write("dump.toml", dumped), plain); });
  EXPECT_NE(unknown.find("dump"), std::string::npos) << unknown;
  Experiment without = loadExperiment(dir.write("plain.toml", kSmallConfig), plain);
  EXPECT_TRUE(without.attachments.empty());
  const ExperimentOutput plain_out = runExperiment(without, dir.path() / "plain");
  EXPECT_EQ(plain_out.table.rows(), 2u);
}

TEST(Experiment, ReferenceFactoriesOfBothFormsGetWhatTheyNeed) {
  TempDir dir("experiment_reference_context");
  ExperimentRegistry r;
  r.addModel("double_integrator", *builtinRegistry().model("double_integrator"));
  r.addController("lqr", *builtinRegistry().controller("lqr"));
  // The original form: the model only.
  r.addReference("model_only", [](ConfigNode& table, const ContinuousDynamics& model) {
    return std::make_unique<ConstantReference>(
        table.vector("x", model.nx(), Vector::Zero(model.nx())), Vector::Zero(model.nu()));
  });
  // The context form: timing, x0, limits and the experiment file's folder.
  std::string directory;
  double dt = 0.0, duration = 0.0;
  Vector x0, lower;
  r.addReference("with_context", [&](ConfigNode&, const ReferenceContext& c) {
    dt = c.dt;
    duration = c.duration;
    x0 = c.x0;
    lower = c.input_lower;
    directory = c.directory.string();
    return std::make_unique<ConstantReference>(Vector::Zero(c.model.nx()),
                                               Vector::Zero(c.model.nu()));
  });
  const std::string with_limits = replaced(kSmallConfig, "mass = 2.0", "input_lower = [-3.0]");
  Experiment a = loadExperiment(
      dir.write("a.toml", replaced(with_limits, "[[controllers]]",
                                   "[reference]\ntype = \"with_context\"\n\n[[controllers]]")),
      r);
  EXPECT_EQ(dt, 0.01);
  EXPECT_EQ(duration, 1.0);
  ASSERT_EQ(x0.size(), 2);
  EXPECT_EQ(x0[0], 1.0);
  ASSERT_EQ(lower.size(), 1);
  EXPECT_EQ(lower[0], -3.0);
  EXPECT_EQ(directory, dir.path().string());
  // Without [experiment] x0 the context's x0 is empty (x0 is then the reference at t = 0).
  (void)loadExperiment(dir.write("b.toml", replaced(replaced(kSmallConfig, "x0 = [1.0, 0.0]\n", ""),
                                                    "[[controllers]]",
                                                    "[reference]\ntype = \"with_context\"\n\n"
                                                    "[[controllers]]")),
                       r);
  EXPECT_EQ(x0.size(), 0);
  Experiment c = loadExperiment(
      dir.write("c.toml",
                replaced(replaced(kSmallConfig, "x0 = [1.0, 0.0]\n", ""), "[[controllers]]",
                         "[reference]\ntype = \"model_only\"\nx = [0.5, 0.0]\n\n"
                         "[[controllers]]")),
      r);
  EXPECT_EQ(c.settings.x0[0], 0.5);
}

/// A PD law on the double integrator that throws at its `throw_at`-th sample.
class ThrowingController final : public Controller {
 public:
  ThrowingController(std::string name, int throw_at)
      : Controller(std::move(name), 2, 1), throw_at_(throw_at) {}

 protected:
  void doReset(double, const VectorCRef&) override { calls_ = 0; }
  void doComputeInput(double, const VectorCRef& x, const ReferenceTrajectory&, VectorRef u,
                      ControllerStats&) override {
    if (calls_++ == throw_at_) throw Error("test controller failure");
    u[0] = -2.0 * x[0] - 3.0 * x[1];
  }

 private:
  int throw_at_;
  int calls_ = 0;
};

// One controller that throws never takes the others down: its run ends at that sample, named in
// the run's metadata, experiment.json and a note under every table, and the next controller runs.
TEST(Experiment, AControllerThatThrowsEndsOnlyItsOwnRun) {
  TempDir dir("isolation");
  ExperimentRegistry registry = builtinRegistry();
  registry.addController("throwing", [](ConfigNode& table, const ControllerContext& c) {
    const int at = static_cast<int>(table.positiveInteger("throw_at", 3));
    return std::make_unique<ThrowingController>(c.name, at);
  });
  const std::string text =
      replaced(kSmallConfig, "[[controllers]]\ntype = \"lqr\"\nname = \"LQR stiff\"",
               "[[controllers]]\ntype = \"throwing\"\nname = \"Broken\"\nthrow_at = 30\n\n"
               "[[controllers]]\ntype = \"lqr\"\nname = \"LQR stiff\"") +
      "\n[table]\nbaseline = \"LQR soft\"\n";
  Experiment e = loadExperiment(dir.write("isolation.toml", text), registry);
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.records.size(), 3u);
  EXPECT_EQ(out.records[0].end, RunEnd::Completed);
  EXPECT_EQ(out.records[1].end, RunEnd::ControllerFailed);
  EXPECT_EQ(out.records[2].end, RunEnd::Completed);  // the next controller ran, whole
  EXPECT_EQ(out.records[2].steps(), 100);
  EXPECT_EQ(out.records[1].steps(), 30);
  EXPECT_TRUE(anyRunEndedEarly(out));
  ASSERT_EQ(out.table.rows(), 3u);
  ASSERT_EQ(out.table.notes().size(), 1u);
  const std::string& note = out.table.notes()[0];
  for (const char* needle : {"'Broken'", "t=0.3 s", "test controller failure"}) {
    EXPECT_NE(note.find(needle), std::string::npos) << needle << " in " << note;
  }
  EXPECT_NE(out.table.markdown().find("Note: " + note), std::string::npos);
  EXPECT_NE(out.table.latex().find("% Note: " + note), std::string::npos);
  ASSERT_TRUE(out.relative.has_value());
  EXPECT_EQ(out.relative->notes(), out.table.notes());
  EXPECT_NE(readFile(out.directory / "comparison.md").find("Note: "), std::string::npos);
  const auto meta = nlohmann::json::parse(readFile(out.directory / "Broken" / "metadata.json"));
  EXPECT_EQ(meta["run"]["end"], "controller_failed");
  EXPECT_EQ(meta["run"]["end_message"], note);
  EXPECT_EQ(meta["metrics"]["controller_failed"]["value"], 1.0);
  const auto summary = nlohmann::json::parse(readFile(out.directory / "experiment.json"));
  EXPECT_EQ(summary["status"], "complete");
  EXPECT_EQ(summary["runs"][1]["end"], "controller_failed");
  // Without a failure no note and nothing ended early.
  Experiment fine = loadExperiment(dir.write("fine.toml", kSmallConfig), builtinRegistry());
  const ExperimentOutput fine_out = runExperiment(fine, dir.path() / "fine");
  EXPECT_TRUE(fine_out.table.notes().empty());
  EXPECT_FALSE(anyRunEndedEarly(fine_out));
}

}  // namespace
}  // namespace octane::experiments
