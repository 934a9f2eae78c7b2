#include "octane/models/urdf/urdf_model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/autodiff.hpp"
#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::models::urdf {
namespace {

namespace mb = octane::models::multibody;
constexpr int kChunk = mb::kTreeAutoDiffChunk;
using Ad = AutoDiffScalarN<kChunk>;

std::vector<std::string> jointStateNames(const UrdfRobot& r) {
  std::vector<std::string> names;
  for (const auto& j : r.joints) names.push_back(j.name);
  for (const auto& j : r.joints) names.push_back(j.name + " rate");
  return names;
}

std::vector<std::string> jointInputNames(const UrdfRobot& r) {
  std::vector<std::string> names;
  for (const auto& j : r.joints) names.push_back(j.name + (j.prismatic ? " force" : " torque"));
  return names;
}

struct UrdfData final : DynamicsData {
  explicit UrdfData(const UrdfModel& m)
      : DynamicsData(m.nx(), m.nu(), 0),
        tree(m.tree()),
        ad(m.tree()),
        llt(m.nq()),
        qdd(m.nq()),
        rhs(m.nq()),
        q_ad(m.nq()),
        v_ad(m.nq()),
        a_ad(m.nq()),
        dtau(m.nq(), 2 * m.nq()) {}

  mb::TreeData<double> tree;
  mb::TreeData<Ad> ad;
  Eigen::LLT<Matrix> llt;
  Vector qdd;
  Vector rhs;
  mb::VecX<Ad> q_ad, v_ad, a_ad;
  Matrix dtau;  ///< d(RNEA + D qdot)/d(q, qdot) at a = qddot
};

int checkedSize(const UrdfRobot& robot) {
  if (robot.tree.nq() == 0 || robot.joints.size() != static_cast<std::size_t>(robot.tree.nq())) {
    throw Error("URDF model '" + robot.name +
                "': expected one joint entry per moving joint and at "
                "least one moving joint");
  }
  return robot.tree.nq();
}

}  // namespace

UrdfModel::UrdfModel(UrdfRobot robot)
    : ContinuousDynamics("urdf " + robot.name, 2 * checkedSize(robot), checkedSize(robot)),
      robot_(std::move(robot)),
      damping_(nq()) {
  setNames(jointStateNames(robot_), jointInputNames(robot_));
  for (int i = 0; i < nq(); ++i) damping_[i] = robot_.joints[static_cast<std::size_t>(i)].damping;
}

UrdfModel::UrdfModel(const std::filesystem::path& file, const UrdfOptions& options)
    : UrdfModel(loadUrdf(file, options)) {}

Vector UrdfModel::stateLower() const {
  Vector x(nx());
  for (int i = 0; i < nq(); ++i) {
    const UrdfJoint& j = robot_.joints[static_cast<std::size_t>(i)];
    x[i] = j.lower;
    x[nq() + i] = -j.velocity;
  }
  return x;
}

Vector UrdfModel::stateUpper() const {
  Vector x(nx());
  for (int i = 0; i < nq(); ++i) {
    const UrdfJoint& j = robot_.joints[static_cast<std::size_t>(i)];
    x[i] = j.upper;
    x[nq() + i] = j.velocity;
  }
  return x;
}

Vector UrdfModel::inputUpper() const {
  Vector u(nu());
  for (int i = 0; i < nq(); ++i) u[i] = robot_.joints[static_cast<std::size_t>(i)].effort;
  return u;
}

Vector UrdfModel::inputLower() const { return -inputUpper(); }

Vector UrdfModel::gravityForces(const VectorCRef& q) const {
  requireSize("URDF model gravityForces q", q.size(), nq());
  requireFinite("URDF model gravityForces q", q);
  mb::TreeData<double> data(robot_.tree);
  const Vector zero = Vector::Zero(nq());
  mb::rnea<double>(robot_.tree, data, q, zero, zero);
  return data.tau;
}

std::unique_ptr<DynamicsData> UrdfModel::doMakeWorkspace() const {
  return std::make_unique<UrdfData>(*this);
}

void UrdfModel::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                       DynamicsData& data) const {
  auto& d = static_cast<UrdfData&>(data);
  const int n = nq();
  mb::computeAllTerms<double>(robot_.tree, d.tree, x.head(n), x.tail(n));
  d.rhs = u - d.tree.tau - damping_.cwiseProduct(x.tail(n));
  d.llt.compute(d.tree.M);
  d.llt.solveInPlace(d.rhs);
  d.f.head(n) = x.tail(n);
  d.f.tail(n) = d.rhs;
}

void UrdfModel::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                           DynamicsData& data) const {
  doCalc(x, u, p, data);
  auto& d = static_cast<UrdfData&>(data);
  const int n = nq();
  d.qdd = d.f.tail(n);
  // d tau/dz of tau = RNEA(q, qdot, qddot) with qddot held: 2n directions, kChunk at a time.
  for (int i = 0; i < n; ++i) {
    d.q_ad[i].value() = x[i];
    d.v_ad[i].value() = x[n + i];
    d.a_ad[i].value() = d.qdd[i];
    d.a_ad[i].derivatives().setZero();
  }
  for (int start = 0; start < 2 * n; start += kChunk) {
    const int count = std::min(kChunk, 2 * n - start);
    for (int i = 0; i < n; ++i) {
      d.q_ad[i].derivatives().setZero();
      d.v_ad[i].derivatives().setZero();
      if (i >= start && i < start + count) d.q_ad[i].derivatives()[i - start] = 1.0;
      if (n + i >= start && n + i < start + count) d.v_ad[i].derivatives()[n + i - start] = 1.0;
    }
    mb::rnea<Ad>(robot_.tree, d.ad, d.q_ad, d.v_ad, d.a_ad);
    for (int r = 0; r < n; ++r) {
      for (int k = 0; k < count; ++k) d.dtau(r, start + k) = d.ad.tau[r].derivatives()[k];
    }
  }
  d.dtau.rightCols(n).diagonal() += damping_;
  d.llt.solveInPlace(d.dtau);
  d.fx.topLeftCorner(n, n).setZero();
  d.fx.topRightCorner(n, n).setIdentity();
  d.fx.bottomRows(n) = -d.dtau;
  d.fu.topRows(n).setZero();
  d.fu.bottomRows(n).setIdentity();
  d.llt.solveInPlace(d.fu.bottomRows(n));
}

}  // namespace octane::models::urdf
