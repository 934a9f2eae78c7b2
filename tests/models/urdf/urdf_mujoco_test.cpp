// Every shipped URDF, and the test robot with every supported feature, against MuJoCo loading the
// same file: joint-space mass matrix, bias forces (gravity, Coriolis and centrifugal) and forward
// dynamics (with the joints' damping) at 200 random states, to 1e-9 relative.
//
// MuJoCo's URDF import fuses links on fixed joints into their parent (fusestatic) and keeps the
// <inertial> elements as given; its joint limits would add constraint forces at random states
// beyond them, and contacts do not exist in the tree model, so both are switched off after loading
// (mjDSBL_LIMIT, mjDSBL_CONTACT). A URDF has no armature, so it stays zero.
//
// MuJoCo diagonalises every full inertia tensor into principal axes when it compiles a model;
// with off-diagonal terms of ~10% of the diagonal (ixy = 0.004 on ixx = 0.05) that decomposition
// is only good to ~1e-7 relative, so the test robot's large link states its tensor in principal
// axes with a rotated inertial frame (urdf_robot_test checks that both forms load to the same
// body), and keeps full tensors with small off-diagonal terms only.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <random>
#include <string>

#include "octane/models/urdf/urdf_model.hpp"

namespace mb = octane::models::multibody;
namespace urdf = octane::models::urdf;

namespace {

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

std::filesystem::path robotFile(const std::string& name) {
  const std::filesystem::path src(OCTANE_SOURCE_DIR);
  if (name == "branched.urdf") return src / "tests" / "models" / "urdf" / "robots" / name;
  return src / "models" / "urdf" / "robots" / name;
}

class UrdfAgainstMujoco : public ::testing::TestWithParam<const char*> {};

TEST_P(UrdfAgainstMujoco, MassMatrixBiasAndForwardDynamicsAt200RandomStates) {
  const std::filesystem::path file = robotFile(GetParam());
  const urdf::UrdfModel model(file);
  const int n = model.nq();

  char error[1000] = "";
  mjModel* m = mj_loadXML(file.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  m->opt.disableflags |= mjDSBL_LIMIT | mjDSBL_CONTACT;
  mjData* d = mj_makeData(m);
  ASSERT_EQ(m->nv, n);

  // Our joint i is MuJoCo's dof dof[i] (MuJoCo orders by its own body tree).
  std::vector<int> qadr(static_cast<std::size_t>(n)), dof(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const urdf::UrdfJoint& j = model.robot().joints[static_cast<std::size_t>(i)];
    const int id = mj_name2id(m, mjOBJ_JOINT, j.name.c_str());
    ASSERT_GE(id, 0) << j.name;
    qadr[static_cast<std::size_t>(i)] = m->jnt_qposadr[id];
    dof[static_cast<std::size_t>(i)] = m->jnt_dofadr[id];
    EXPECT_EQ(m->jnt_type[id], j.prismatic ? mjJNT_SLIDE : mjJNT_HINGE) << j.name;
    // MuJoCo reads <dynamics damping> too; no armature.
    EXPECT_EQ(m->dof_damping[dof[static_cast<std::size_t>(i)]], j.damping) << j.name;
    EXPECT_EQ(m->dof_armature[dof[static_cast<std::size_t>(i)]], 0.0) << j.name;
  }

  auto ws = model.makeWorkspace();
  mb::TreeData<double> td(model.tree());
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd M_full(n, n);
  Eigen::MatrixXd M_mj(n, n);
  Eigen::VectorXd c_mj(n), a_mj(n);
  double worst_M = 0.0, worst_c = 0.0, worst_a = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd x(2 * n), u(n);
    for (int i = 0; i < n; ++i) {
      const urdf::UrdfJoint& j = model.robot().joints[static_cast<std::size_t>(i)];
      x[i] = j.prismatic ? 0.5 * unit(rng) : 3.14 * unit(rng);
      x[n + i] = 2.0 * unit(rng);
      u[i] = (std::isfinite(j.effort) ? j.effort : 10.0) * unit(rng);
    }
    mj_resetData(m, d);
    for (int i = 0; i < n; ++i) {
      d->qpos[qadr[static_cast<std::size_t>(i)]] = x[i];
      d->qvel[dof[static_cast<std::size_t>(i)]] = x[n + i];
      d->qfrc_applied[dof[static_cast<std::size_t>(i)]] = u[i];
    }
    mj_forward(m, d);
    mj_fullM(m, M_full.data(), d->qM);  // symmetric: the storage order does not matter
    for (int i = 0; i < n; ++i) {
      const int di = dof[static_cast<std::size_t>(i)];
      c_mj[i] = d->qfrc_bias[di];
      a_mj[i] = d->qacc[di];
      for (int k = 0; k < n; ++k) M_mj(i, k) = M_full(di, dof[static_cast<std::size_t>(k)]);
    }
    mb::computeAllTerms<double>(model.tree(), td, x.head(n), x.tail(n));
    model.calc(x, u, *ws);
    worst_M = std::max(worst_M, relErr(td.M, M_mj));
    worst_c = std::max(worst_c, relErr(td.tau, c_mj));
    worst_a = std::max(worst_a, relErr(ws->f.tail(n), a_mj));
  }
  EXPECT_LT(worst_M, 1e-9);
  EXPECT_LT(worst_c, 1e-9);
  EXPECT_LT(worst_a, 1e-9);
  RecordProperty("worst_M", std::to_string(worst_M));
  RecordProperty("worst_c", std::to_string(worst_c));
  RecordProperty("worst_qddot", std::to_string(worst_a));
  mj_deleteData(d);
  mj_deleteModel(m);
}

INSTANTIATE_TEST_SUITE_P(ShippedAndTestRobots, UrdfAgainstMujoco,
                         ::testing::Values("mini_ssrms.urdf", "two_link_arm.urdf", "branched.urdf"),
                         [](const auto& info) {
                           std::string s = info.param;
                           return s.substr(0, s.find('.'));
                         });

}  // namespace
