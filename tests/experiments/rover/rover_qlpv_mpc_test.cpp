// The qLPV-NMPC on the rover system: the scheduling fixed point, convergence on a piece of the
// paper scenario, RTI against the converged mode, the OCA-box fallback, no allocation, settings.
// Short horizons and a few samples keep the run time low; the full scenario runs in make paper.
#include "octane/experiments/rover/qlpv_mpc.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::ControllerStats;
using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::experiments::RoverAllocationController;
using octane::experiments::RoverAllocationSettings;
using octane::experiments::RoverAllocator;
using octane::experiments::RoverQlpv;
using octane::experiments::RoverQlpvMpcController;
using octane::experiments::RoverQlpvMpcSettings;
using octane::experiments::RoverReference;
using octane::experiments::RoverSchedulingMode;
using octane::experiments::RoverSchedulingPoint;
using octane::experiments::RoverSystem;

const RoverSystem& model() {
  static const RoverSystem m;
  return m;
}

const RoverReference& reference() {
  static const RoverReference r(model());
  return r;
}

// In the middle of the move: the reference accelerates, so the prediction is not trivial.
constexpr double kStart = 2.0;

Vector referenceState(double t) {
  Vector x(40), u(20);
  reference().evaluate(t, x, u);
  return x;
}

// The plant: the nonlinear RoverSystem, RK4 with 1 ms steps over one 10 ms sample.
void plantStep(const Vector& u, Vector& x) {
  static auto d = model().makeData();
  constexpr int kSubsteps = 10;
  const double h = 0.01 / kSubsteps;
  Vector k1(40), k2(40), k3(40), k4(40);
  for (int s = 0; s < kSubsteps; ++s) {
    model().calc(x, u, *d);
    k1 = d->f;
    model().calc(x + 0.5 * h * k1, u, *d);
    k2 = d->f;
    model().calc(x + 0.5 * h * k2, u, *d);
    k3 = d->f;
    model().calc(x + h * k3, u, *d);
    k4 = d->f;
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

RoverQlpvMpcSettings shortHorizon(int N) {
  RoverQlpvMpcSettings s;
  s.problem.horizon = N;
  return s;
}

struct Sample {
  ControllerStats stats;
  Vector u;
  int qp_iterations = 0;
};

// Closed loop from the reference state at kStart over `samples` samples.
std::vector<Sample> closedLoop(RoverQlpvMpcController& c, int samples,
                               const std::function<void(int)>& after = {}) {
  Vector x = referenceState(kStart);
  c.reset(kStart, x);
  std::vector<Sample> out;
  for (int i = 0; i < samples; ++i) {
    Sample s;
    s.u = Vector::Zero(20);
    c.computeInput(kStart + 0.01 * i, x, reference(), s.u, s.stats);
    s.qp_iterations = c.qpIterations();
    out.push_back(s);
    if (after) after(i);
    plantStep(s.u, x);
  }
  return out;
}

TEST(RoverQlpvMpc, FixedPointPredictionIsTheQlpvRolloutOfItsInputs) {
  RoverQlpvMpcSettings s = shortHorizon(6);
  s.mpc.tolerance = 1e-10;
  s.mpc.max_iterations = 40;
  // The QP solved far below the default 1e-6, so that its prediction meets its dynamics to 1e-10.
  s.mpc.qp.tol_primal = s.mpc.qp.tol_stationarity = s.mpc.qp.tol_complementarity = 1e-9;
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  const Vector x = referenceState(kStart);
  c.reset(kStart, x);
  Vector u(20);
  ControllerStats stats;
  c.computeInput(kStart, x, reference(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Success) << "QP: " << toString(c.qpStatus());
  EXPECT_GT(stats.iterations, 1);
  EXPECT_LT(stats.residual, s.mpc.tolerance);
  EXPECT_EQ(stats.iterations, c.schedulingIterations());
  EXPECT_EQ(u, c.predictedInputs().col(0));

  // Roll the QP's inputs through the qLPV model discretised at the midpoints of the QP's own
  // prediction: at the fixed point that is the prediction itself.
  const Matrix& Y = c.predictedStates();
  const Matrix& U = c.predictedInputs();
  const RoverQlpv qlpv(model());
  auto data = qlpv.makeData();
  Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
  Vector dd(40), zd(12);
  Vector y = x;
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < s.problem.horizon; ++k) {
    const Vector rho = 0.5 * (Y.col(k) + Y.col(k + 1));
    EXPECT_LT((rho - c.schedulingStates().col(k)).cwiseAbs().maxCoeff(), 1e-10) << k;
    qlpv.discretise(rho, s.problem.dt, *data, Ad, Bd, dd, Cd, Dd, zd);
    y = (Ad * y + Bd * U.col(k) + dd).eval();
    worst = std::max(worst, (y - Y.col(k + 1)).cwiseAbs().maxCoeff());
    scale = std::max(scale, (Y.col(k + 1) - Y.col(k)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9) << "step size " << scale;
  // The prediction moves (this is not a trivial fixed point at rest).
  EXPECT_GT(scale, 1e-4);
}

TEST(RoverQlpvMpc, SchedulingIterationConvergesOnThePaperScenario) {
  RoverQlpvMpcSettings s = shortHorizon(10);
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  const auto run = closedLoop(c, 8);
  int total = 0;
  for (std::size_t i = 0; i < run.size(); ++i) {
    const auto& st = run[i].stats;
    EXPECT_EQ(st.status, SolveStatus::Success) << i;
    EXPECT_GE(st.iterations, 1) << i;
    EXPECT_LE(st.iterations, s.mpc.max_iterations) << i;
    EXPECT_LT(st.residual, s.mpc.tolerance) << i;
    EXPECT_GT(run[i].qp_iterations, 0) << i;
    total += st.iterations;
    std::printf("sample %zu: %d scheduling iterations, final change %.2e, %d QP iterations\n", i,
                st.iterations, st.residual, run[i].qp_iterations);
  }
  // After the cold first sample the shifted prediction is a good guess: fewer iterations.
  EXPECT_LE(run.back().stats.iterations, run.front().stats.iterations);
  EXPECT_EQ(c.samples(), 8);
  EXPECT_EQ(c.fallbacks(), 0);
  EXPECT_EQ(c.iterationCapHits(), 0);
  EXPECT_GT(total, 8);
}

TEST(RoverQlpvMpc, RealTimeIterationStaysCloseToTheConvergedMode) {
  RoverQlpvMpcSettings conv = shortHorizon(10);
  RoverQlpvMpcSettings rti = conv;
  rti.mpc.mode = RoverSchedulingMode::RealTimeIteration;
  RoverQlpvMpcController c_conv("nmpc", model(), reference(), conv);
  RoverQlpvMpcController c_rti("nmpc-rti", model(), reference(), rti);
  const auto a = closedLoop(c_conv, 8);
  const auto b = closedLoop(c_rti, 8);
  double worst = 0.0, size = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].stats.iterations, 1) << i;
    EXPECT_EQ(b[i].stats.status, SolveStatus::Success) << i;
    EXPECT_GT(b[i].stats.residual, 0.0) << i;  // the change against the shifted guess
    if (i > 0) worst = std::max(worst, (a[i].u - b[i].u).cwiseAbs().maxCoeff());
    size = std::max(size, a[i].u.cwiseAbs().maxCoeff());
  }
  std::printf("RTI vs converged: largest input difference %.3e (largest input %.1f)\n", worst,
              size);
  // One iteration per sample on the shifted prediction tracks the converged inputs closely.
  EXPECT_LT(worst, 1e-2 * size);
  EXPECT_GT(worst, 0.0);  // but it is not the same controller
}

TEST(RoverQlpvMpc, QpFailureFallsBackToOcaBox) {
  RoverQlpvMpcSettings s = shortHorizon(5);
  s.mpc.qp.max_iterations = 1;         // the IPM cannot converge in one iteration: MaxIterations
  s.mpc.qp.try_unconstrained = false;  // (the limits are inactive here: the check would solve it)
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  RoverAllocationSettings box;
  box.allocator = RoverAllocator::OcaBox;
  RoverAllocationController oca_box("box", model(), reference().load(), box);
  const Vector x = referenceState(kStart);
  c.reset(kStart, x);
  oca_box.reset(kStart, x);
  Vector u(20), u_box(20);
  ControllerStats stats, box_stats;
  for (int i = 0; i < 2; ++i) {
    c.computeInput(kStart, x, reference(), u, stats);
    oca_box.computeInput(kStart, x, reference(), u_box, box_stats);
    EXPECT_EQ(stats.status, SolveStatus::Fallback);
    EXPECT_EQ(c.qpStatus(), SolveStatus::MaxIterations);
    EXPECT_TRUE(c.usedFallback());
    EXPECT_TRUE(u.allFinite());
    EXPECT_LT((u - u_box).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_EQ(c.fallbacks(), 2);
  EXPECT_GT(u.norm(), 1.0);  // it holds the load
}

// Largest |tau_j| (either arm) and largest minimum-norm wheel torque over a predicted horizon.
void peaks(const RoverQlpvMpcController& c, std::array<double, 7>& joint, double& wheel) {
  const Matrix& U = c.predictedInputs();
  joint.fill(0.0);
  wheel = 0.0;
  for (int k = 0; k < U.cols(); ++k) {
    for (int i = 0; i < 2; ++i) {
      for (std::size_t j = 0; j < 7; ++j) {
        joint[j] =
            std::max(joint[j], std::abs(U(RoverSystem::jointTorque(i, static_cast<int>(j)), k)));
      }
      const Eigen::Vector4d w =
          c.wheelTorqueMap() * U.block<3, 1>(RoverSystem::roverWrench(i, 0), k);
      wheel = std::max(wheel, w.cwiseAbs().maxCoeff());
    }
  }
}

TEST(RoverQlpvMpc, ActuatorLimitsAreRespectedByThePrediction) {
  // Unconstrained first (the paper's limits are far away here), then limits at half its peaks.
  RoverQlpvMpcSettings s = shortHorizon(5);
  RoverQlpvMpcController free_c("nmpc", model(), reference(), s);
  closedLoop(free_c, 2);
  std::array<double, 7> joint{};
  double wheel = 0.0;
  peaks(free_c, joint, wheel);
  for (std::size_t j = 0; j < 7; ++j) s.problem.joint_torque_limit[j] = 0.5 * joint[j];
  s.problem.wheel_torque_limit = 0.5 * wheel;
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  const auto run = closedLoop(c, 2);
  for (const auto& r : run) EXPECT_EQ(r.stats.status, SolveStatus::Success);
  peaks(c, joint, wheel);
  int active = 0;
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_LE(joint[j], s.problem.joint_torque_limit[j] * (1 + 1e-6)) << j;
    if (joint[j] > s.problem.joint_torque_limit[j] * (1 - 1e-6)) ++active;
  }
  EXPECT_GE(active, 3);  // most joints run into their halved limit
  EXPECT_LE(wheel, s.problem.wheel_torque_limit * (1 + 1e-6));
  EXPECT_GT(wheel, s.problem.wheel_torque_limit * (1 - 1e-6));
}

// Allocations of `samples` samples at the reference state of kStart, after one sample outside
// the count; `status` is the last sample's.
long allocationsAfterFirstSample(const RoverQlpvMpcSettings& s, int samples, SolveStatus& status) {
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  const Vector x = referenceState(kStart);
  Vector u(20);
  ControllerStats stats;
  c.reset(kStart, x);
  c.computeInput(kStart, x, reference(), u, stats);
  octane::testing::AllocationCounter count;
  for (int i = 1; i <= samples; ++i) c.computeInput(kStart + 0.01 * i, x, reference(), u, stats);
  status = stats.status;
  return count.allocations();
}

TEST(RoverQlpvMpc, ComputeInputDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  for (const auto mode : {RoverSchedulingMode::Converged, RoverSchedulingMode::RealTimeIteration}) {
    for (const bool check : {true, false}) {  // QPs by the unconstrained check, or by the IPM
      RoverQlpvMpcSettings s = shortHorizon(4);
      s.mpc.mode = mode;
      s.mpc.qp.try_unconstrained = check;
      RoverQlpvMpcController c("nmpc", model(), reference(), s);
      Vector x = referenceState(kStart);
      Vector u(20);
      ControllerStats stats;
      c.reset(kStart, x);
      bool checked = false;  // whether a last QP of a sample came from the check
      {
        octane::testing::AllocationCounter count;
        for (int i = 0; i < 3; ++i) {
          c.computeInput(kStart + 0.01 * i, x, reference(), u, stats);
          checked = checked || c.qpResult().unconstrained;
        }
        EXPECT_EQ(count.allocations(), 0) << toString(mode) << ", check " << check;
      }
      EXPECT_EQ(stats.status, SolveStatus::Success);
      EXPECT_EQ(checked, check);
    }
  }
  // The fallback path too.
  RoverQlpvMpcSettings s = shortHorizon(4);
  s.mpc.qp.max_iterations = 1;
  s.mpc.qp.try_unconstrained = false;
  SolveStatus status = SolveStatus::Success;
  EXPECT_EQ(allocationsAfterFirstSample(s, 1, status), 0);
  EXPECT_EQ(status, SolveStatus::Fallback);
}

// The stages discretised on two threads: every sample's input and prediction are those of one
// thread, bit for bit, and the loop still does not allocate.
TEST(RoverQlpvMpc, ThreadsChangeNoBit) {
  std::vector<Matrix> predictions[2];
  std::vector<Sample> runs[2];
  for (const int threads : {1, 2}) {
    RoverQlpvMpcSettings s = shortHorizon(10);
    s.mpc.threads = threads;
    RoverQlpvMpcController c("nmpc", model(), reference(), s);
    auto& plans = predictions[threads - 1];
    runs[threads - 1] = closedLoop(c, 5, [&](int) { plans.push_back(c.predictedStates()); });
  }
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].stats.status, SolveStatus::Success) << i;
    EXPECT_EQ(runs[0][i].u, runs[1][i].u) << i;
    EXPECT_EQ(predictions[0][i], predictions[1][i]) << i;
    EXPECT_EQ(runs[0][i].stats.iterations, runs[1][i].stats.iterations) << i;
  }
  RoverQlpvMpcSettings s = shortHorizon(10);
  s.mpc.threads = 2;
  SolveStatus status = SolveStatus::Fallback;
  EXPECT_EQ(allocationsAfterFirstSample(s, 2, status), 0);  // the first starts OpenMP's threads
  EXPECT_EQ(status, SolveStatus::Success);
}

std::string settingsError(const std::function<void(RoverQlpvMpcSettings&)>& edit) {
  RoverQlpvMpcSettings s;
  edit(s);
  return octane::testing::messageOf(
      [&] { RoverQlpvMpcController c("nmpc", model(), reference(), s); });
}

TEST(RoverQlpvMpc, BadSettingsNameTheField) {
  const std::vector<std::pair<std::string, std::function<void(RoverQlpvMpcSettings&)>>> cases = {
      {"problem.horizon", [](auto& s) { s.problem.horizon = 0; }},
      {"problem.dt", [](auto& s) { s.problem.dt = -0.01; }},
      {"problem.dt", [](auto& s) { s.problem.dt = NAN; }},
      {"problem.tracking: RoverTrackingWeights.joint_velocity",
       [](auto& s) { s.problem.tracking.joint_velocity = -1; }},
      {"problem.effort: RoverAllocationWeights.joint[3]",
       [](auto& s) { s.problem.effort.joint[3] = 0.0; }},
      {"problem.terminal_scale", [](auto& s) { s.problem.terminal_scale = INFINITY; }},
      {"problem.joint_torque_limit[2]", [](auto& s) { s.problem.joint_torque_limit[2] = -5.0; }},
      {"problem.wheel_torque_limit", [](auto& s) { s.problem.wheel_torque_limit = 0.0; }},
      {"mpc: QlpvMpcSettings.tolerance", [](auto& s) { s.mpc.tolerance = 0.0; }},
      {"mpc: QlpvMpcSettings.max_iterations", [](auto& s) { s.mpc.max_iterations = 0; }},
      {"mpc: QlpvMpcSettings.threads", [](auto& s) { s.mpc.threads = 0; }},
      {"mpc: QlpvMpcSettings.qp: ", [](auto& s) { s.mpc.qp.max_iterations = 0; }},
      {"qlpv: ", [](auto& s) { s.qlpv.series_order = 0; }},
  };
  for (const auto& [field, edit] : cases) {
    const std::string msg = settingsError(edit);
    EXPECT_NE(msg.find("RoverQlpvMpcSettings." + field), std::string::npos) << field << ": " << msg;
  }
  EXPECT_EQ(settingsError([](auto&) {}), "");
}

TEST(RoverQlpvMpc, ScheduleAtTheStartOptionally) {
  RoverQlpvMpcSettings s = shortHorizon(4);
  s.mpc.scheduling_point = RoverSchedulingPoint::Start;
  RoverQlpvMpcController c("nmpc", model(), reference(), s);
  const Vector x = referenceState(kStart);
  c.reset(kStart, x);
  Vector u(20);
  ControllerStats stats;
  c.computeInput(kStart, x, reference(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Success);
  const Matrix& Y = c.predictedStates();
  // rho_k is the previous iterate's y_k, which equals the final one to the tolerance.
  for (int k = 0; k < s.problem.horizon; ++k) {
    EXPECT_LT((c.schedulingStates().col(k) - Y.col(k)).cwiseAbs().maxCoeff(), s.mpc.tolerance) << k;
  }
  EXPECT_EQ(c.schedulingStates().col(0), x);
}

}  // namespace
