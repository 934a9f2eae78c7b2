// The URDF loader: the shipped mini-SSRMS against the rover system's arm with its base locked
// (same DH table and link boxes), fixed-joint merging, joint order and subsets, limits, gravity,
// and a clear error for every kind of bad or unsupported file.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "octane/experiments/rover/system.hpp"
#include "octane/models/urdf/urdf_model.hpp"
#include "octane/testing/error_message.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;
namespace urdf = octane::models::urdf;
using octane::testing::messageOf;

namespace {

std::filesystem::path shipped(const std::string& name) {
  return std::filesystem::path(OCTANE_SOURCE_DIR) / "models" / "urdf" / "robots" / name;
}
std::filesystem::path testRobot(const std::string& name) {
  return std::filesystem::path(OCTANE_SOURCE_DIR) / "tests" / "models" / "urdf" / "robots" / name;
}

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

TEST(UrdfRobot, MiniSsrmsIsTheRoverArmWithItsBaseLocked) {
  const urdf::UrdfModel model(shipped("mini_ssrms.urdf"));
  ASSERT_EQ(model.nq(), 7);
  const ox::RoverSystemParameters params;
  const ox::RoverArm arm(params, "L");
  mb::TreeData<double> rover(arm.tree());
  mb::TreeData<double> ours(model.tree());
  const int ee = model.tree().frameIndex("end_effector");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst_M = 0.0, worst_c = 0.0, worst_pose = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 10, 1> q, v;
    q << 3.0 * unit(rng), 3.0 * unit(rng), 3.14 * unit(rng),
        Eigen::Matrix<double, 7, 1>::Random() * 3.0;
    v << 0.0, 0.0, 0.0, Eigen::Matrix<double, 7, 1>::Random() * 2.0;  // the base is locked
    mb::computeAllTerms<double>(arm.tree(), rover, q, v);
    mb::computeAllTerms<double>(model.tree(), ours, q.tail<7>(), v.tail<7>());
    worst_M = std::max(worst_M, relErr(ours.M, rover.M.bottomRightCorner<7, 7>()));
    worst_c = std::max(worst_c, relErr(ours.tau, rover.tau.tail<7>()));
    // The end-effector in frame 0 of the arm (0.4 m above the rover's ground point).
    mb::Transform<double> frame0;
    frame0.R = Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    frame0.p = Eigen::Vector3d(q[0], q[1], params.arm_base_height);
    const mb::Transform<double> expected =
        frame0.inverse() * mb::framePose<double>(arm.tree(), rover, arm.endEffectorFrame());
    const mb::Transform<double> got = mb::framePose<double>(model.tree(), ours, ee);
    worst_pose = std::max({worst_pose, (got.R - expected.R).cwiseAbs().maxCoeff(),
                           (got.p - expected.p).cwiseAbs().maxCoeff()});
  }
  EXPECT_LT(worst_M, 1e-12);
  EXPECT_LT(worst_c, 1e-12);
  EXPECT_LT(worst_pose, 1e-12);
}

TEST(UrdfRobot, MiniSsrmsLimitsNamesAndHoldingTorques) {
  const urdf::UrdfModel model(shipped("mini_ssrms.urdf"));
  Eigen::VectorXd effort(7);
  effort << 300, 300, 300, 300, 100, 100, 100;
  EXPECT_EQ(model.inputUpper(), effort);
  EXPECT_EQ(model.inputLower(), -effort);
  EXPECT_EQ(model.stateUpper().head(7), Eigen::VectorXd::Constant(7, 4.71238898038469));
  EXPECT_EQ(model.stateUpper().tail(7), Eigen::VectorXd::Constant(7, 2.0));
  EXPECT_EQ(model.stateLower().tail(7), Eigen::VectorXd::Constant(7, -2.0));
  EXPECT_EQ(model.stateNames()[2], "shoulder_pitch");
  EXPECT_EQ(model.stateNames()[9], "shoulder_pitch rate");
  EXPECT_EQ(model.inputNames()[6], "wrist_roll torque");
  // docs/system.md: holding the arm's own weight at theta0 takes about (0, 8, -151, -52, -6, 3, 0).
  Eigen::VectorXd theta0(7);
  theta0 << 84.05, 70.89, 52.13, 95.90, 42.10, -80.63, 89.13;
  const Eigen::VectorXd g = model.gravityForces(theta0 * M_PI / 180.0);
  Eigen::VectorXd expected(7);
  expected << 0, 8, -151, -52, -6, 3, 0;
  EXPECT_LT((g - expected).cwiseAbs().maxCoeff(), 0.5) << g.transpose();
}

TEST(UrdfRobot, TwoLinkArmCarriesItsWeldedToolAndDamping) {
  const urdf::UrdfModel model(shipped("two_link_arm.urdf"));
  ASSERT_EQ(model.nq(), 2);
  // Stretched out horizontally: q grows from +x towards -z (right hand about +y), so gravity
  // pulls q up and holding takes negative torques: the links' and the tool's moments.
  const Eigen::VectorXd g = model.gravityForces(Eigen::VectorXd::Zero(2));
  EXPECT_NEAR(g[0], -9.81 * (2.0 * 0.5 + 1.5 * 1.4 + 0.5 * 1.85), 1e-12);
  EXPECT_NEAR(g[1], -9.81 * (1.5 * 0.4 + 0.5 * 0.85), 1e-12);
  EXPECT_EQ(model.robot().joints[0].damping, 0.1);
  EXPECT_EQ(model.robot().joints[1].damping, 0.05);
  // Damping alone decelerates: at rest in zero gravity, qddot = -M^-1 D qdot.
  urdf::UrdfOptions no_gravity;
  no_gravity.gravity.setZero();
  const urdf::UrdfModel weightless(shipped("two_link_arm.urdf"), no_gravity);
  EXPECT_EQ(weightless.gravityForces(Eigen::VectorXd::Zero(2)), Eigen::VectorXd::Zero(2));
  auto ws = weightless.makeWorkspace();
  Eigen::VectorXd x(4);
  x << 0.3, -0.2, 0.0, 0.0;
  weightless.calc(x, Eigen::VectorXd::Zero(2), *ws);
  EXPECT_EQ(ws->f, Eigen::VectorXd::Zero(4));
}

TEST(UrdfRobot, BranchedTreeKeepsFileOrderAndNormalisesAxes) {
  const urdf::UrdfModel model(testRobot("branched.urdf"));
  ASSERT_EQ(model.nq(), 4);
  const char* names[] = {"tilted", "slider", "spinner", "wrist"};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(model.robot().joints[static_cast<std::size_t>(i)].name, names[i]);
  EXPECT_TRUE(model.robot().joints[1].prismatic);
  EXPECT_EQ(model.inputNames()[1], "slider force");
  EXPECT_EQ(model.stateLower()[2], -INFINITY);  // continuous
  EXPECT_EQ(model.inputUpper()[2], INFINITY);   // no <limit>
  const auto& bodies = model.tree().bodies();
  EXPECT_EQ(bodies[1].parent, 0);
  EXPECT_EQ(bodies[2].parent, 0);  // a branch: slider and spinner both ride on the trunk
  EXPECT_EQ(bodies[3].parent, 2);  // the wrist rides on the rotor (through the welded weight)
  EXPECT_NEAR((bodies[0].axis - Eigen::Vector3d(1, 2, 2) / 3.0).norm(), 0.0, 1e-15);
  // The rotor body carries the rotor and its welded weight.
  EXPECT_NEAR(bodies[2].inertia.m, 0.8 + 0.4, 1e-15);
  EXPECT_GE(model.tree().frameIndex("rotor_weight"), 0);
}

TEST(UrdfRobot, AJointSubsetLocksTheOthersAtZero) {
  const urdf::UrdfModel full(testRobot("branched.urdf"));
  urdf::UrdfOptions options;
  options.joints = {"spinner", "tilted"};  // any order: q follows the file's
  const urdf::UrdfModel sub(testRobot("branched.urdf"), options);
  ASSERT_EQ(sub.nq(), 2);
  EXPECT_EQ(sub.robot().joints[0].name, "tilted");
  EXPECT_EQ(sub.robot().joints[1].name, "spinner");
  mb::TreeData<double> df(full.tree()), ds(sub.tree());
  Eigen::VectorXd qf = Eigen::VectorXd::Zero(4), vf = Eigen::VectorXd::Zero(4);
  qf << 0.4, 0.0, -1.1, 0.0;
  vf << 0.7, 0.0, 1.3, 0.0;
  const Eigen::Vector2d qs(0.4, -1.1), vs(0.7, 1.3);
  mb::computeAllTerms<double>(full.tree(), df, qf, vf);
  mb::computeAllTerms<double>(sub.tree(), ds, qs, vs);
  const int idx[] = {0, 2};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(ds.tau[i], df.tau[idx[i]], 1e-12);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(ds.M(i, k), df.M(idx[i], idx[k]), 1e-12);
  }
}

// A full inertia tensor I = R D R^T in the link frame and the principal moments D in an inertial
// frame rotated by R are the same body.
TEST(UrdfRobot, FullInertiaTensorEqualsItsPrincipalAxesForm) {
  const double roll = 0.4, pitch = 0.1, yaw = -0.3;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Matrix3d I = R * Eigen::Vector3d(0.05, 0.04, 0.03).asDiagonal() * R.transpose();
  auto g = [](double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return std::string(buf);
  };
  auto xml = [&](const std::string& rpy, const std::string& inertia) {
    return "<robot name=\"r\"><link name=\"base\"/><joint name=\"j1\" type=\"continuous\">"
           "<parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0.3 -0.4 0.8\"/></joint>"
           "<joint name=\"j2\" type=\"continuous\"><parent link=\"l1\"/><child link=\"l2\"/>"
           "<origin xyz=\"0.2 0 0\"/><axis xyz=\"1 0 0\"/></joint>"
           "<link name=\"l1\"><inertial><origin xyz=\"0.1 0.05 0.2\" rpy=\"" +
           rpy +
           "\"/>"
           "<mass value=\"2.5\"/>" +
           inertia +
           "</inertial></link>"
           "<link name=\"l2\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" "
           "ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link></robot>";
  };
  const urdf::UrdfRobot principal = urdf::parseUrdf(
      xml(g(roll) + " " + g(pitch) + " " + g(yaw),
          "<inertia ixx=\"0.05\" ixy=\"0\" ixz=\"0\" iyy=\"0.04\" iyz=\"0\" izz=\"0.03\"/>"),
      "principal.urdf");
  const urdf::UrdfRobot full = urdf::parseUrdf(
      xml("0 0 0", "<inertia ixx=\"" + g(I(0, 0)) + "\" ixy=\"" + g(I(0, 1)) + "\" ixz=\"" +
                       g(I(0, 2)) + "\" iyy=\"" + g(I(1, 1)) + "\" iyz=\"" + g(I(1, 2)) +
                       "\" izz=\"" + g(I(2, 2)) + "\"/>"),
      "full.urdf");
  mb::TreeData<double> a(principal.tree), b(full.tree);
  const Eigen::Vector2d q(0.7, -1.2), v(1.5, -0.5);
  mb::computeAllTerms<double>(principal.tree, a, q, v);
  mb::computeAllTerms<double>(full.tree, b, q, v);
  EXPECT_LT(relErr(a.M, b.M), 1e-15);
  EXPECT_LT(relErr(a.tau, b.tau), 1e-15);
}

TEST(UrdfRobot, FindsShippedRobotsByName) {
  EXPECT_EQ(urdf::findRobotFile("mini_ssrms.urdf").filename(), "mini_ssrms.urdf");
  const std::string msg = messageOf([] { urdf::findRobotFile("no_such_robot.urdf"); });
  EXPECT_NE(msg.find("no_such_robot.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("looked in"), std::string::npos) << msg;
}

// The exact Jacobians: on the well-conditioned two-link arm against central differences to 1e-7;
// on the mini-SSRMS, whose first axis is vertical, nothing depends on q1 (the fx column is zero to
// the last bit) and fu is M^-1.
TEST(UrdfModel, JacobiansAreExact) {
  const urdf::UrdfModel arm(shipped("two_link_arm.urdf"));
  auto ws = arm.makeWorkspace();
  Eigen::VectorXd x(4), u(2);
  x << 0.7, -1.1, 1.3, -0.4;
  u << 12.0, -3.0;
  arm.calcDiff(x, u, *ws);
  const Eigen::MatrixXd fx = ws->fx, fu = ws->fu;
  const double h = 1e-5;
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd xp = x, xm = x, up = u, um = u;
    if (k < 4) {
      xp[k] += h;
      xm[k] -= h;
    } else {
      up[k - 4] += h;
      um[k - 4] -= h;
    }
    arm.calc(xp, up, *ws);
    const Eigen::VectorXd fp = ws->f;
    arm.calc(xm, um, *ws);
    const Eigen::VectorXd numeric = (fp - ws->f) / (2.0 * h);
    const Eigen::VectorXd analytic =
        k < 4 ? Eigen::VectorXd(fx.col(k)) : Eigen::VectorXd(fu.col(k - 4));
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(),
              1e-7 * std::max(1.0, numeric.cwiseAbs().maxCoeff()))
        << "column " << k;
  }

  const urdf::UrdfModel ssrms(shipped("mini_ssrms.urdf"));
  auto ws7 = ssrms.makeWorkspace();
  Eigen::VectorXd x7 = Eigen::VectorXd::LinSpaced(14, -1.0, 1.3);
  ssrms.calcDiff(x7, Eigen::VectorXd::Constant(7, 20.0), *ws7);
  EXPECT_EQ(ws7->fx.col(0).cwiseAbs().maxCoeff(), 0.0);
  mb::TreeData<double> td(ssrms.tree());
  mb::crba<double>(ssrms.tree(), td, x7.head(7));
  EXPECT_LT((td.M * ws7->fu.bottomRows(7) - Eigen::MatrixXd::Identity(7, 7)).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_EQ(ws7->fu.topRows(7).cwiseAbs().maxCoeff(), 0.0);
}

// ---- errors ----

// A one-joint robot; pieces replaced per test.
std::string robot(const std::string& joint_type = "revolute", const std::string& axis = "0 0 1",
                  const std::string& inertial =
                      "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
                      "ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" "
                      "izz=\"0.1\"/></inertial>",
                  const std::string& joint_extra = "", const std::string& robot_extra = "") {
  return "<robot name=\"r\"><link name=\"base\"/>"
         "<joint name=\"j1\" type=\"" +
         joint_type +
         "\"><parent link=\"base\"/><child link=\"l1\"/>"
         "<axis xyz=\"" +
         axis + "\"/><limit lower=\"-1\" upper=\"1\" effort=\"5\" velocity=\"1\"/>" + joint_extra +
         "</joint><link name=\"l1\">" + inertial + "</link>" + robot_extra + "</robot>";
}

std::string loadError(const std::string& xml, const urdf::UrdfOptions& options = {}) {
  return messageOf([&] { urdf::parseUrdf(xml, "test.urdf", options); });
}

void expectMentions(const std::string& msg, std::initializer_list<const char*> words) {
  EXPECT_FALSE(msg.empty());
  for (const char* w : words)
    EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' in: " << msg;
}

TEST(UrdfRobotErrors, TheGoodOneLoads) {
  EXPECT_EQ(loadError(robot()), "");
  EXPECT_EQ(loadError(robot("continuous")), "");
  EXPECT_EQ(loadError(robot("prismatic")), "");
}

TEST(UrdfRobotErrors, MissingAndMalformedFiles) {
  expectMentions(messageOf([] { urdf::loadUrdf("/nonexistent/arm.urdf"); }),
                 {"/nonexistent/arm.urdf", "not found"});
  expectMentions(loadError("<robot name=\"r\"><link name=\"a\"></robot>"),
                 {"test.urdf:1", "malformed XML"});
  expectMentions(loadError("<mujoco/>"), {"test.urdf", "<robot>", "<mujoco>"});
  // Well-formed XML that urdfdom refuses: a joint without a parent link.
  expectMentions(loadError("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint "
                           "name=\"j\" type=\"revolute\"><child link=\"b\"/><limit effort=\"1\" "
                           "velocity=\"1\"/></joint></robot>"),
                 {"test.urdf", "not a valid URDF"});
}

TEST(UrdfRobotErrors, BadInertias) {
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"0\"/><inertia ixx=\"0.1\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>")),
                 {"test.urdf", "link 'l1'", "<mass value>", "positive"});
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"1\"/><inertia ixx=\"0\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>")),
                 {"test.urdf", "link 'l1'", "<inertia>", "positive definite"});
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0.2\" "
                                 "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>")),
                 {"link 'l1'", "positive definite", "-0.1"});
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\"/></inertial>")),
                 {"link 'l1'", "triangle inequality"});
  // A joint that moves only massless links.
  expectMentions(loadError(robot("revolute", "0 0 1", "")), {"joint 'j1'", "moves no mass"});
}

TEST(UrdfRobotErrors, BadAndUnsupportedJoints) {
  expectMentions(loadError(robot("revolute", "0 0 0")),
                 {"test.urdf", "joint 'j1'", "<axis xyz>", "non-zero"});
  expectMentions(loadError(robot("floating")), {"joint 'j1'", "floating", "not supported"});
  expectMentions(loadError(robot("planar")), {"joint 'j1'", "planar", "not supported"});
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>",
                                 "<mimic joint=\"j0\" multiplier=\"2\"/>")),
                 {"joint 'j1'", "mimic", "not supported"});
  expectMentions(loadError(robot("revolute", "0 0 1",
                                 "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>",
                                 "<dynamics damping=\"0.1\" friction=\"0.3\"/>")),
                 {"joint 'j1'", "friction", "0.3"});
  expectMentions(loadError(robot("fixed")), {"test.urdf", "no moving joint"});
}

TEST(UrdfRobotErrors, TransmissionsAreRefusedUnlessIgnored) {
  const std::string xml =
      robot("revolute", "0 0 1",
            "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" "
            "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>",
            "", "<transmission name=\"t1\"><joint name=\"j1\"/></transmission>");
  expectMentions(loadError(xml), {"test.urdf", "transmission 't1'", "ignore_transmissions"});
  urdf::UrdfOptions ignore;
  ignore.ignore_transmissions = true;
  EXPECT_EQ(loadError(xml, ignore), "");
}

TEST(UrdfRobotErrors, JointSubsetNamingWhatTheFileLacks) {
  urdf::UrdfOptions options;
  options.joints = {"j7"};
  expectMentions(loadError(robot(), options), {"test.urdf", "no joint 'j7'", "j1"});
  options.joints = {"j1", "j1"};
  expectMentions(loadError(robot(), options), {"'j1'", "twice"});
  urdf::UrdfOptions bad_gravity;
  bad_gravity.gravity[2] = NAN;
  expectMentions(loadError(robot(), bad_gravity), {"gravity"});
}

}  // namespace
