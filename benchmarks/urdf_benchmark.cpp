// A robot from its URDF against MuJoCo loading the same file, in one run: the shipped mini-SSRMS
// (7 DOF). octane's forward dynamics (UrdfModel::calc: mass matrix, bias forces, Cholesky solve)
// against mj_forward; octane's full derivatives (calcDiff: fx and fu, 2 nq + nq directions)
// against mjd_transitionFD (forward differences, one mj_step-like pass per direction) on the
// same model with a motor per joint, so that both differentiate with respect to states and inputs.
// Contacts and joint limits are off in MuJoCo (the tree model has neither).

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "octane/models/urdf/urdf_model.hpp"

namespace {

const std::filesystem::path kFile =
    std::filesystem::path(OCTANE_SOURCE_DIR) / "models" / "urdf" / "robots" / "mini_ssrms.urdf";

const octane::models::urdf::UrdfModel& model() {
  static const octane::models::urdf::UrdfModel m(kFile);
  return m;
}

octane::Vector state() {
  octane::Vector x(14);
  x << 1.467, 1.237, 0.910, 1.674, 0.735, -1.407, 1.556,  // near the rover's nominal arm angles
      0.3, -0.2, 0.5, -0.4, 0.1, 0.6, -0.3;
  return x;
}

octane::Vector input() { return octane::Vector::Constant(7, 20.0); }

// MuJoCo's model of the URDF, with a motor on every joint (a URDF declares no actuators): load
// the URDF, save it as MJCF, add the motors, load that.
mjModel* loadWithMotors() {
  char error[1000] = "";
  mjModel* urdf = mj_loadXML(kFile.c_str(), nullptr, error, sizeof error);
  if (urdf == nullptr) throw std::runtime_error(error);
  const std::string tmp = "/tmp/octane_urdf_bench_" + std::to_string(::getpid()) + ".xml";
  if (mj_saveLastXML(tmp.c_str(), urdf, error, sizeof error) == 0) throw std::runtime_error(error);
  mj_deleteModel(urdf);
  std::stringstream ss;
  ss << std::ifstream(tmp).rdbuf();
  std::string xml = ss.str();
  std::string motors = "<actuator>";
  for (const auto& j : model().robot().joints) motors += "<motor joint=\"" + j.name + "\"/>";
  motors += "</actuator>\n";
  const auto end = xml.rfind("</mujoco>");
  if (end == std::string::npos) throw std::runtime_error("no </mujoco> in the saved model");
  xml.insert(end, motors);
  std::ofstream(tmp) << xml;
  mjModel* m = mj_loadXML(tmp.c_str(), nullptr, error, sizeof error);
  std::remove(tmp.c_str());
  if (m == nullptr) throw std::runtime_error(error);
  m->opt.disableflags |= mjDSBL_LIMIT | mjDSBL_CONTACT;
  return m;
}

struct Mj {
  Mj() : m(loadWithMotors()), d(mj_makeData(m)) {
    const octane::Vector x = state();
    const octane::Vector u = input();
    for (int i = 0; i < 7; ++i) {
      const int id = mj_name2id(m, mjOBJ_JOINT,
                                model().robot().joints[static_cast<std::size_t>(i)].name.c_str());
      d->qpos[m->jnt_qposadr[id]] = x[i];
      d->qvel[m->jnt_dofadr[id]] = x[7 + i];
    }
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = u[i];
  }
  ~Mj() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Mj(const Mj&) = delete;
  Mj& operator=(const Mj&) = delete;
  mjModel* m;
  mjData* d;
};

void BM_MujocoForward(benchmark::State& st) {
  Mj mj;
  for (auto _ : st) {
    mj_forward(mj.m, mj.d);
    benchmark::DoNotOptimize(mj.d->qacc);
  }
}
BENCHMARK(BM_MujocoForward);

void BM_MujocoTransitionFD(benchmark::State& st) {
  Mj mj;
  const int n = 2 * mj.m->nv + mj.m->na;
  std::vector<mjtNum> A(static_cast<std::size_t>(n * n)), B(static_cast<std::size_t>(n * mj.m->nu));
  for (auto _ : st) {
    mjd_transitionFD(mj.m, mj.d, 1e-6, 0, A.data(), B.data(), nullptr, nullptr);
    benchmark::DoNotOptimize(A.data());
  }
  st.counters["directions"] = 2 * mj.m->nv + mj.m->nu;
}
BENCHMARK(BM_MujocoTransitionFD);

void BM_UrdfForwardDynamics(benchmark::State& st) {
  auto ws = model().makeWorkspace();
  const octane::Vector x = state();
  const octane::Vector u = input();
  for (auto _ : st) {
    model().calc(x, u, *ws);
    benchmark::DoNotOptimize(ws->f.data());
  }
}
BENCHMARK(BM_UrdfForwardDynamics);

void BM_UrdfDerivatives(benchmark::State& st) {
  auto ws = model().makeWorkspace();
  const octane::Vector x = state();
  const octane::Vector u = input();
  for (auto _ : st) {
    model().calcDiff(x, u, *ws);
    benchmark::DoNotOptimize(ws->fx.data());
  }
}
BENCHMARK(BM_UrdfDerivatives);

}  // namespace

BENCHMARK_MAIN();
