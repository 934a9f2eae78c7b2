// The rover system's dynamics against MuJoCo's mj_forward on the equivalent model, in one run:
// all dynamics terms (both G_i, c_i, J_i, Jdot_i qdot_i, load terms), the constrained forward
// dynamics (one KKT solve; MuJoCo with two weld equalities), and the model Jacobians.

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <string>

#include "../tests/models/multibody/mjcf_writer.hpp"
#include "octane/experiments/rover/system.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;

namespace {

const ox::RoverSystem& system() {
  static const ox::RoverSystem s;
  return s;
}

octane::Vector state() {
  octane::Vector y = system().nominalState();
  for (int k = 0; k < 20; ++k) y(20 + k) = 0.05 * ((k % 5) - 2);
  return y;
}

std::string mjcf(bool welds) {
  const auto& s = system();
  const mb::Inertia<double>& load = s.loadInertia();
  std::string xml =
      "<mujoco><compiler angle=\"radian\" inertiafromgeom=\"false\"/>"
      "<option gravity=\"0 0 -9.81\"><flag contact=\"disable\"/></option><worldbody>\n" +
      octane::testing::treeBodies(s.arm(0).tree()) + octane::testing::treeBodies(s.arm(1).tree()) +
      "<body name=\"load\" pos=\"0 0 1.2\"><freejoint/>" + octane::testing::inertial(load) +
      "</body></worldbody>";
  if (welds) {
    xml +=
        "<equality><weld body1=\"L_arm_joint7\" body2=\"load\"/>"
        "<weld body1=\"R_arm_joint7\" body2=\"load\"/></equality>";
  }
  return xml + "</mujoco>\n";
}

struct Mj {
  explicit Mj(bool welds) {
    m = octane::testing::loadMjcf(mjcf(welds), welds ? "bench_welds" : "bench");
    d = mj_makeData(m);
    const octane::Vector y = state();
    for (int k = 0; k < 20; ++k) {
      d->qpos[k] = y(k);
      d->qvel[k] = y(20 + k);
    }
  }
  ~Mj() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  mjModel* m;
  mjData* d;
};

void BM_MujocoForward(benchmark::State& st) {
  Mj mj(false);
  for (auto _ : st) {
    mj_forward(mj.m, mj.d);
    benchmark::DoNotOptimize(mj.d->qacc);
  }
}
BENCHMARK(BM_MujocoForward);

void BM_MujocoForwardWelded(benchmark::State& st) {
  Mj mj(true);
  for (auto _ : st) {
    mj_forward(mj.m, mj.d);
    benchmark::DoNotOptimize(mj.d->qacc);
  }
}
BENCHMARK(BM_MujocoForwardWelded);

void BM_OctaneAllTerms(benchmark::State& st) {
  auto d = system().makeData();
  const octane::Vector y = state();
  for (auto _ : st) {
    system().computeTerms(y, *d);
    benchmark::DoNotOptimize(d->terms.Mt);
  }
}
BENCHMARK(BM_OctaneAllTerms);

void BM_OctaneConstrainedForwardDynamics(benchmark::State& st) {
  auto d = system().makeData();
  const octane::Vector y = state();
  const octane::Vector u = octane::Vector::Constant(20, 1.0);
  for (auto _ : st) {
    system().calc(y, u, *d);
    benchmark::DoNotOptimize(d->f);
  }
}
BENCHMARK(BM_OctaneConstrainedForwardDynamics);

void BM_OctaneModelJacobians(benchmark::State& st) {
  auto d = system().makeData();
  const octane::Vector y = state();
  const octane::Vector u = octane::Vector::Constant(20, 1.0);
  for (auto _ : st) {
    system().calcDiff(y, u, *d);
    benchmark::DoNotOptimize(d->fx);
  }
}
BENCHMARK(BM_OctaneModelJacobians);

// The previous calcDiff, kept as RoverSystem::calcDiffByAutodiff: fx by 40-direction autodiff of
// the whole evaluation (calcDiff above: per-tree 20 directions through the KKT factorisation).
void BM_OctaneModelJacobiansWholeAutodiff(benchmark::State& st) {
  auto d = system().makeData();
  const octane::Vector y = state();
  const octane::Vector u = octane::Vector::Constant(20, 1.0);
  for (auto _ : st) {
    system().calcDiffByAutodiff(y, u, *d);
    benchmark::DoNotOptimize(d->fx);
  }
}
BENCHMARK(BM_OctaneModelJacobiansWholeAutodiff);

}  // namespace

BENCHMARK_MAIN();
