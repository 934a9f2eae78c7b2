// Mecanum wheel kinematics (docs/system.md section 1 and erratum 1) and the wheels' spin inertia,
// which has no MuJoCo twin: checked against its closed form and against the wheels' energy.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/system.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;

namespace {

struct Wheels {
  ox::RoverSystemParameters p;
  ox::RoverArm arm{p, "L"};
  const mb::MecanumDrive& drive = arm.drive();
  double s = p.wheel_radius, a = p.wheel_a, b = p.wheel_b;
};

TEST(MecanumWheels, MatchEquations6And7) {
  Wheels w;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-2, 2);
  Eigen::VectorXd rates(4);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d nu(U(rng), U(rng), U(rng));
    w.drive.wheelRates(nu, rates);
    const double ab = w.a + w.b;
    EXPECT_NEAR(w.s * rates(0), nu(0) - nu(1) - ab * nu(2), 1e-12);
    EXPECT_NEAR(w.s * rates(1), nu(0) + nu(1) + ab * nu(2), 1e-12);
    EXPECT_NEAR(w.s * rates(2), nu(0) + nu(1) - ab * nu(2), 1e-12);
    EXPECT_NEAR(w.s * rates(3), nu(0) - nu(1) + ab * nu(2), 1e-12);
    EXPECT_NEAR(rates(3), rates(0) + rates(1) - rates(2), 1e-12);  // eq 8's dependent wheel
    EXPECT_LT((w.drive.bodyTwist(rates) - nu).norm(), 1e-12);
  }
}

TEST(MecanumWheels, Erratum1DerivedYawRateHoldsPrintedOneDoesNot) {
  Wheels w;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-3, 3);
  Eigen::VectorXd rates(4);
  double worst_printed = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    // Random rates of the three independent wheels; the fourth follows from eq 8.
    rates(0) = U(rng);
    rates(1) = U(rng);
    rates(2) = U(rng);
    rates(3) = rates(0) + rates(1) - rates(2);
    const Eigen::Vector3d nu = w.drive.bodyTwist(rates);
    const double derived = w.s * (rates(1) - rates(2)) / (2 * (w.a + w.b));
    const double derived_alt = w.s * (rates(3) - rates(0)) / (2 * (w.a + w.b));
    const double printed = w.s * (rates(2) - rates(0)) / (2 * (w.a + w.b));
    EXPECT_NEAR(nu(2), derived, 1e-12);
    EXPECT_NEAR(nu(2), derived_alt, 1e-12);
    EXPECT_NEAR(nu(0), w.s * (rates(0) + rates(1)) / 2, 1e-12);
    EXPECT_NEAR(nu(1), w.s * (rates(2) - rates(0)) / 2, 1e-12);
    // The printed form is v_y / (a + b), not the yaw rate.
    EXPECT_NEAR(printed, nu(1) / (w.a + w.b), 1e-12);
    worst_printed = std::max(worst_printed, std::abs(printed - nu(2)));
  }
  EXPECT_GT(worst_printed, 0.1);  // the paper's eq 8 violates eqs 6-7
}

TEST(MecanumWheels, MinimumNormWheelTorquesProduceTheWrench) {
  Wheels w;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-50, 50);
  Eigen::VectorXd tau(4), other(4);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d M(U(rng), U(rng), U(rng));
    w.drive.wheelTorques(M, tau);
    EXPECT_LT((w.drive.W().transpose() * tau / w.s - M).norm(), 1e-10);
    // Any other solution differs by a null-space vector of W^T and is longer.
    const Eigen::Vector4d null(1, 1, -1, -1);  // W^T null = 0 (eq 8: w4 = w1 + w2 - w3)
    EXPECT_LT((w.drive.W().transpose() * null).norm(), 1e-12);
    other = tau + 0.3 * null;
    EXPECT_GT(other.norm(), tau.norm());
    EXPECT_NEAR(tau.dot(null), 0.0, 1e-10);
    // The exposed map is the one wheelTorques applies.
    EXPECT_LT((w.drive.torqueMap() * M - tau).norm(), 1e-12 * (1.0 + tau.norm()));
  }
}

TEST(MecanumWheels, SpinInertiaMatchesClosedFormAndEnergy) {
  Wheels w;
  // Closed form for this layout: (I_w / s^2) W^T W = (4 I_w / s^2) diag(1, 1, (a + b)^2),
  // isotropic in translation, so constant in world coordinates with no Coriolis term.
  const double k = 4 * w.p.wheel_spin_inertia / (w.s * w.s);
  const Eigen::Matrix3d closed = Eigen::Vector3d(k, k, k * (w.a + w.b) * (w.a + w.b)).asDiagonal();
  EXPECT_LT((w.drive.spinInertiaMatrix() - closed).norm(), 1e-12);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-2, 2);
  Eigen::VectorXd rates(4);
  for (int trial = 0; trial < 50; ++trial) {
    const double psi = 3 * U(rng);
    const Eigen::Vector3d qd(U(rng), U(rng), U(rng));
    Eigen::Matrix3d M_w;
    Eigen::Vector3d c_w;
    ox::wheelSpinTerms<double>(w.drive.spinInertiaMatrix(), psi, qd, M_w, c_w);
    EXPECT_LT((M_w - closed).norm(), 1e-12);
    EXPECT_LT(c_w.norm(), 1e-12);
    // Energy of the spinning wheels, 1/2 I_w sum(w_j^2), equals 1/2 qd^T M_w qd.
    const Eigen::Vector3d nu(std::cos(psi) * qd(0) + std::sin(psi) * qd(1),
                             -std::sin(psi) * qd(0) + std::cos(psi) * qd(1), qd(2));
    w.drive.wheelRates(nu, rates);
    EXPECT_NEAR(0.5 * w.p.wheel_spin_inertia * rates.squaredNorm(), 0.5 * qd.dot(M_w * qd), 1e-12);
  }
  // An anisotropic spin inertia does produce the Coriolis term Mdot qd - 1/2 dM/dq(qd, qd):
  // check it against finite differences of M_w(psi).
  const Eigen::Matrix3d K =
      (Eigen::Matrix3d() << 2, 0.3, 0.1, 0.3, 1, 0.2, 0.1, 0.2, 0.5).finished();
  const double psi = 0.7, h = 1e-6;
  const Eigen::Vector3d qd(0.4, -0.9, 1.3);
  Eigen::Matrix3d Mp, Mm, M0;
  Eigen::Vector3d c, dummy;
  ox::wheelSpinTerms<double>(K, psi + h, qd, Mp, dummy);
  ox::wheelSpinTerms<double>(K, psi - h, qd, Mm, dummy);
  ox::wheelSpinTerms<double>(K, psi, qd, M0, c);
  const Eigen::Matrix3d dM = (Mp - Mm) / (2 * h);
  Eigen::Vector3d expected = qd(2) * dM * qd;
  expected(2) -= 0.5 * qd.dot(dM * qd);
  EXPECT_LT((c - expected).norm(), 1e-8);
  EXPECT_GT(c.norm(), 0.1);
}

TEST(MecanumWheels, BadLayoutsAreRejected) {
  EXPECT_THROW(mb::MecanumDrive({}, 0.1, 0.005), octane::Error);
  const std::vector<mb::MecanumWheel> wheels = {{Eigen::Vector2d(0.2, 0.25), -0.785},
                                                {Eigen::Vector2d(0.2, -0.25), 0.785},
                                                {Eigen::Vector2d(-0.2, 0.25), 0.785}};
  EXPECT_THROW(mb::MecanumDrive(wheels, -0.1, 0.005), octane::Error);
  EXPECT_THROW(mb::MecanumDrive(wheels, 0.1, 0.0), octane::Error);
  // All rollers parallel to the rolling direction: no sideways motion, W has rank 2.
  const std::vector<mb::MecanumWheel> plain = {{Eigen::Vector2d(0.2, 0.25), 0.0},
                                               {Eigen::Vector2d(0.2, -0.25), 0.0},
                                               {Eigen::Vector2d(-0.2, 0.25), 0.0}};
  EXPECT_THROW(mb::MecanumDrive(plain, 0.1, 0.005), octane::Error);
  Wheels w;
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(w.drive.wheelRates(Eigen::Vector3d::Zero(), wrong), octane::Error);
}

}  // namespace
