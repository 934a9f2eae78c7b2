// The rigid-body algorithms against MuJoCo as an independent engine: the paper's two rover-arm
// trees (planar base as slide-slide-hinge, links as boxes with the same inertias) written as MJCF,
// compared at 200 random states: mass matrices, bias forces (gravity + Coriolis/centrifugal),
// end-effector positions, orientations and Jacobians, to 1e-9 relative.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>
#include <string>

#include "mjcf_writer.hpp"
#include "octane/experiments/rover/system.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;
using octane::testing::mjName;

namespace {

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

class MujocoTwin : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string xml =
        "<mujoco model=\"rover_system\">\n"
        "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
        "<option gravity=\"0 0 -9.81\"><flag contact=\"disable\"/></option>\n"
        "<worldbody>\n" +
        octane::testing::treeBodies(arm_L_.tree()) + octane::testing::treeBodies(arm_R_.tree()) +
        "</worldbody>\n</mujoco>\n";
    m_ = octane::testing::loadMjcf(xml, "trees");
    d_ = mj_makeData(m_);
  }
  void TearDown() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }

  ox::RoverSystemParameters params_;
  ox::RoverArm arm_L_{params_, "L"};
  ox::RoverArm arm_R_{params_, "R"};
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
};

TEST_F(MujocoTwin, TreeTermsAgreeAt200RandomStates) {
  ASSERT_EQ(m_->nv, 20);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  std::uniform_real_distribution<double> ang(-3.14, 3.14);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  Eigen::MatrixXd M_mj(m_->nv, m_->nv);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp(3, m_->nv), jacr(3, m_->nv);
  double worst_M = 0, worst_c = 0, worst_p = 0, worst_R = 0, worst_J = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 10, 1> q[2], v[2];
    for (int i = 0; i < 2; ++i) {
      q[i] << pos(rng), pos(rng), ang(rng), ang(rng), ang(rng), ang(rng), ang(rng), ang(rng),
          ang(rng), ang(rng);
      for (int k = 0; k < 10; ++k) v[i](k) = rate(rng);
      const ox::RoverArm& arm = i == 0 ? arm_L_ : arm_R_;
      for (int k = 0; k < 10; ++k) {
        const int j = mj_name2id(
            m_, mjOBJ_JOINT, mjName(arm.tree().bodies()[static_cast<std::size_t>(k)].name).c_str());
        ASSERT_GE(j, 0);
        d_->qpos[m_->jnt_qposadr[j]] = q[i](k);
        d_->qvel[m_->jnt_dofadr[j]] = v[i](k);
      }
    }
    mj_forward(m_, d_);
    mj_fullM(m_, M_mj.data(), d_->qM);  // symmetric, so row/column-major does not matter
    for (int i = 0; i < 2; ++i) {
      const ox::RoverArm& arm = i == 0 ? arm_L_ : arm_R_;
      const int off = ox::RoverSystem::armCoordinates(i);
      // The trees are listed in the MJCF in the order of their joints, so dofs are contiguous.
      const int j0 = mj_name2id(m_, mjOBJ_JOINT, mjName(arm.tree().bodies()[0].name).c_str());
      ASSERT_EQ(m_->jnt_dofadr[j0], off);
      mb::TreeData<double> td(arm.tree());
      mb::crba<double>(arm.tree(), td, q[i]);
      worst_M = std::max(worst_M, relErr(td.M, M_mj.block(off, off, 10, 10)));
      const Eigen::Matrix<double, 10, 1> zero = Eigen::Matrix<double, 10, 1>::Zero();
      mb::rnea<double>(arm.tree(), td, q[i], v[i], zero);
      worst_c = std::max(
          worst_c, relErr(td.tau, Eigen::Map<const Eigen::VectorXd>(d_->qfrc_bias + off, 10)));
      mb::forwardKinematics<double>(arm.tree(), td, q[i], v[i]);
      const int ee = arm.endEffectorFrame();
      const mb::Transform<double> X = mb::framePose<double>(arm.tree(), td, ee);
      const int site = mj_name2id(
          m_, mjOBJ_SITE, mjName(arm.tree().frames()[static_cast<std::size_t>(ee)].name).c_str());
      ASSERT_GE(site, 0);
      const Eigen::Map<const Eigen::Vector3d> p_mj(d_->site_xpos + 3 * site);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_mj(d_->site_xmat +
                                                                                9 * site);
      worst_p = std::max(worst_p, relErr(X.p, p_mj));
      worst_R = std::max(worst_R, relErr(X.R, R_mj));
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10);
      mb::frameJacobian<double>(arm.tree(), td, ee, J);
      mj_jacSite(m_, d_, jacp.data(), jacr.data(), site);
      Eigen::Matrix<double, 6, 10> J_mj;
      J_mj.topRows<3>() = jacr.middleCols(off, 10);
      J_mj.bottomRows<3>() = jacp.middleCols(off, 10);
      worst_J = std::max(worst_J, relErr(J, J_mj));
    }
  }
  RecordProperty("worst_mass_matrix", std::to_string(worst_M));
  std::printf(
      "worst relative errors vs MuJoCo: M %.2e, bias %.2e, ee position %.2e, "
      "ee orientation %.2e, Jacobian %.2e\n",
      worst_M, worst_c, worst_p, worst_R, worst_J);
  EXPECT_LT(worst_M, 1e-9);
  EXPECT_LT(worst_c, 1e-9);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  EXPECT_LT(worst_J, 1e-9);
}

// A branching tree with skewed axes, prismatic joints, offsets and full inertias exercises the
// general paths (the rover trees only have coordinate axes).
TEST(MujocoGeneralTree, BranchingTreeWithGeneralAxesAgrees) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  mb::KinematicTree tree;
  const int parents[] = {-1, 0, 1, 1, 3, 0, 5, -1};
  for (int k = 0; k < 8; ++k) {
    mb::Body b;
    b.name = "b" + std::to_string(k);
    b.parent = parents[k];
    b.placement.p = Eigen::Vector3d(U(rng), U(rng), U(rng));
    b.placement.R =
        Eigen::AngleAxisd(2 * U(rng), Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized())
            .toRotationMatrix();
    b.joint = (k % 3 == 1) ? mb::JointType::kPrismatic : mb::JointType::kRevolute;
    b.axis =
        k == 0 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Matrix3d Rb =
        Eigen::AngleAxisd(U(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ic =
        Rb * mb::boxInertia(1.0 + k, Eigen::Vector3d(0.3 + 0.1 * k, 0.2, 0.5)) * Rb.transpose();
    b.inertia = mb::Inertia<double>::fromCom(1.0 + k, Eigen::Vector3d(U(rng), U(rng), U(rng)), Ic);
    tree.addBody(b);
  }
  mb::Frame f;
  f.name = "tip";
  f.body = 4;
  f.placement.p = Eigen::Vector3d(0.3, -0.2, 0.1);
  f.placement.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const int tip = tree.addFrame(f);
  const std::string xml =
      "<mujoco><compiler angle=\"radian\" inertiafromgeom=\"false\"/>"
      "<option gravity=\"0 0 -9.81\"><flag contact=\"disable\"/></option><worldbody>\n" +
      octane::testing::treeBodies(tree) + "</worldbody></mujoco>\n";
  mjModel* m = octane::testing::loadMjcf(xml, "general");
  mjData* d = mj_makeData(m);
  ASSERT_EQ(m->nv, 8);
  mb::TreeData<double> td(tree);
  Eigen::MatrixXd M_mj(8, 8);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp(3, 8), jacr(3, 8);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(8), v(8);
    for (int k = 0; k < 8; ++k) {
      q(k) = 2 * U(rng);
      v(k) = 2 * U(rng);
      const int j = mj_name2id(m, mjOBJ_JOINT, ("b" + std::to_string(k)).c_str());
      d->qpos[m->jnt_qposadr[j]] = q(k);
      d->qvel[m->jnt_dofadr[j]] = v(k);
      ASSERT_EQ(m->jnt_dofadr[j], k);
    }
    mj_forward(m, d);
    mj_fullM(m, M_mj.data(), d->qM);
    mb::computeAllTerms<double>(tree, td, q, v);
    worst = std::max(worst, relErr(td.M, M_mj));
    worst = std::max(worst, relErr(td.tau, Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, 8)));
    const int site = mj_name2id(m, mjOBJ_SITE, "tip");
    const mb::Transform<double> X = mb::framePose<double>(tree, td, tip);
    worst =
        std::max(worst, relErr(X.p, Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site)));
    worst =
        std::max(worst, relErr(X.R, Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
                                        d->site_xmat + 9 * site)));
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 8);
    mb::frameJacobian<double>(tree, td, tip, J);
    mj_jacSite(m, d, jacp.data(), jacr.data(), site);
    worst = std::max(worst, relErr(J.topRows<3>(), jacr));
    worst = std::max(worst, relErr(J.bottomRows<3>(), jacp));
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  std::printf("general tree: worst relative error vs MuJoCo %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
