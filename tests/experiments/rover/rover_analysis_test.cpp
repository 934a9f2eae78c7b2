#include "octane/experiments/rover/analysis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>

#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

namespace mb = models::multibody;

/// One system for every test: building it solves the grasp IK.
const RoverSystem& rover() {
  static const RoverSystem system;
  return system;
}

/// A hand-made record of `steps` steps of dt at the nominal state, inputs all `u`.
RunRecord nominalRecord(int steps, double dt, const Vector& u) {
  const RoverSystem& system = rover();
  RunRecord r;
  r.controller = "hand made";
  r.state_names = system.stateNames();
  r.input_names = system.inputNames();
  r.dt = dt;
  r.t = Vector::LinSpaced(steps + 1, 0.0, steps * dt);
  r.x = system.nominalState().replicate(1, steps + 1);
  r.x_ref = r.x;
  r.u = u.replicate(1, steps);
  r.u_ref = r.u;
  r.stats.resize(static_cast<std::size_t>(steps));
  r.compute_time = Vector::Zero(steps);
  return r;
}

/// The grasp map G = [GammaT_L^T, GammaT_R^T] at state y.
Eigen::Matrix<double, 6, 12> graspMap(const VectorCRef& y) {
  auto d = rover().makeData();
  rover().computeTerms(y, *d);
  Eigen::Matrix<double, 6, 12> G;
  G.leftCols<6>() = d->terms.GammaT[0].transpose();
  G.rightCols<6>() = d->terms.GammaT[1].transpose();
  return G;
}

/// Inputs that realise the contact wrenches Q at rest (qdd = 0) at state y.
Vector inputsFor(const VectorCRef& y, const VectorCRef& Q) {
  auto d = rover().makeData();
  Vector u(20);
  rover().inverseDynamics(y, Vector::Zero(20), Q, *d, u);
  return u;
}

/// The wrench the grasps must apply to hold the load at rest at state y.
Vector holdingWrench(const VectorCRef& y) {
  auto d = rover().makeData();
  Vector w(6);
  rover().loadWrench(y, Vector::Zero(20), *d, w);
  return w;
}

const NamedValue& metric(const std::vector<NamedValue>& values, const std::string& key) {
  for (const auto& v : values) {
    if (v.key == key) return v;
  }
  throw std::runtime_error("no metric " + key);
}

TEST(RoverAnalysis, ContactWrenchesAreForwardDynamicsAfterTheInput) {
  const RoverSystem& system = rover();
  // Different inputs per step, so a shift by one step would be seen.
  RunRecord r = nominalRecord(3, 0.01, Vector::Zero(20));
  Vector y = system.nominalState();
  y(20 + 3) = 0.1;  // a joint rate, so the state-dependent terms are not trivial
  for (int k = 0; k <= 3; ++k) r.x.col(k) = y;
  for (int k = 0; k < 3; ++k) {
    r.u.col(k) = inputsFor(y, Vector::Zero(12));
    r.u(RoverSystem::jointTorque(k % 2, 1), k) += 10.0 * (k + 1);  // arm joint 2 torque
    r.u(RoverSystem::roverWrench(k % 2, 0), k) += 5.0 * (k + 1);   // rover force x
  }
  LoadReference reference;
  const RoverSignals s = computeRoverSignals(system, reference, r);
  auto d = system.makeData();
  for (int k = 0; k <= 3; ++k) {
    const int ku = std::min(k, 2);  // the last sample repeats the last input
    system.forwardDynamics(r.x.col(k), r.u.col(ku), *d);
    EXPECT_EQ(Vector(s.Q.col(k)), Vector(d->terms.Q)) << "sample " << k;
    for (int i = 0; i < 2; ++i) {
      EXPECT_DOUBLE_EQ(s.contact_moment(i, k), d->terms.Q.segment<3>(6 * i).norm());
      EXPECT_DOUBLE_EQ(s.contact_force(i, k), d->terms.Q.segment<3>(6 * i + 3).norm());
      EXPECT_DOUBLE_EQ(s.rover_force(i, k),
                       r.u.col(ku).segment<2>(RoverSystem::roverWrench(i, 0)).norm());
      EXPECT_DOUBLE_EQ(s.rover_moment(i, k), std::abs(r.u(RoverSystem::roverWrench(i, 2), ku)));
      EXPECT_DOUBLE_EQ(s.joint_torque_norm(i, k),
                       r.u.col(ku).segment<7>(RoverSystem::jointTorque(i, 0)).norm());
    }
    Vector tw(8);
    system.wheelTorques(r.u.col(ku), tw);
    EXPECT_EQ(Vector(s.wheel_torque.col(k)), tw);
  }
}

TEST(RoverAnalysis, MinimumNormSplitHasNoSqueezeAndAnInternalWrenchIsExactlyTheSqueeze) {
  const RoverSystem& system = rover();
  const Vector y = system.nominalState();
  const Eigen::Matrix<double, 6, 12> G = graspMap(y);
  const Eigen::Matrix<double, 6, 6> GGt = G * G.transpose();
  const Vector w = holdingWrench(y);
  const Vector Q_min = G.transpose() * GGt.ldlt().solve(w);  // Q = G^+ w

  // An internal wrench: project an arbitrary wrench onto null(G). A 200 N squeeze along the
  // line between the grasps plus moments.
  Vector raw(12);
  raw << 5.0, -3.0, 2.0, 0.0, 200.0, 0.0, -1.0, 4.0, 0.5, 0.0, -200.0, 10.0;
  const Vector internal = raw - G.transpose() * GGt.ldlt().solve(G * raw);
  ASSERT_LT((G * internal).norm(), 1e-9);
  ASSERT_GT(internal.segment<3>(3).norm(), 100.0);

  RunRecord r = nominalRecord(2, 0.01, Vector::Zero(20));
  r.u.col(0) = inputsFor(y, Q_min);
  r.u.col(1) = inputsFor(y, Q_min + internal);
  const RoverSignals s = computeRoverSignals(system, LoadReference(), r);

  // The inputs realise the intended wrenches (the model's forward dynamics inverts them).
  EXPECT_LT((s.Q.col(0) - Q_min).norm(), 1e-8 * (1.0 + Q_min.norm()));
  EXPECT_LT((s.Q.col(1) - Q_min - internal).norm(), 1e-8 * (1.0 + internal.norm()));
  EXPECT_LT(s.squeeze.col(0).norm(), 1e-8 * Q_min.norm());
  EXPECT_LT((s.squeeze.col(1) - internal).norm(), 1e-8 * internal.norm());
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(s.squeeze_force(i, 1), internal.segment<3>(6 * i + 3).norm(), 1e-6);
    EXPECT_NEAR(s.squeeze_moment(i, 1), internal.segment<3>(6 * i).norm(), 1e-6);
    EXPECT_LT(s.squeeze_force(i, 0), 1e-6);
  }
  // Holding the load needs contact forces of about half its weight per arm.
  EXPECT_NEAR(s.contact_force(0, 0), 0.5 * 10.0 * 9.81, 5.0);

  const std::vector<NamedValue> m = roverMetrics(s, r);
  // Over the two steps the squeeze is 0 then |internal_F_L|.
  const double fL = internal.segment<3>(3).norm();
  EXPECT_NEAR(metric(m, "squeeze_force_peak.L").value, fL, 1e-6);
  EXPECT_NEAR(metric(m, "squeeze_force_rms.L").value, fL / std::sqrt(2.0), 1e-6);
  EXPECT_EQ(metric(m, "squeeze_force_peak.L").unit, "N");
}

TEST(RoverAnalysis, WheelAnglesAreExactForConstantRates) {
  const RoverSystem& system = rover();
  Vector y = system.nominalState();
  // Rover L drives and turns, rover R slides sideways: constant wheel rates at a constant
  // state (the record is hand made; it does not have to be a solution of the dynamics).
  y(20) = 0.3;
  y(21) = -0.2;
  y(22) = 0.1;
  y(31) = 0.4;
  const int steps = 7;
  const double dt = 0.05;
  RunRecord r = nominalRecord(steps, dt, Vector::Zero(20));
  for (int k = 0; k <= steps; ++k) r.x.col(k) = y;
  const RoverSignals s = computeRoverSignals(system, LoadReference(), r);
  Vector rates(8);
  system.wheelRates(y, rates);
  ASSERT_GT(rates.cwiseAbs().minCoeff(), 0.1);
  EXPECT_EQ(Vector(s.wheel_angle.col(0)), Vector::Zero(8));
  for (int k = 0; k <= steps; ++k) {
    EXPECT_LT((s.wheel_angle.col(k) - rates * r.t[k]).norm(), 1e-13) << "sample " << k;
  }
}

TEST(RoverAnalysis, LoadErrorIsZeroAtTheNominalStateAndTheStartOfTheReference) {
  const RoverSystem& system = rover();
  RunRecord r = nominalRecord(1, 0.01, inputsFor(system.nominalState(), Vector::Zero(12)));
  r.t << 0.0, 0.0;  // both samples at t = 0, where the reference is the nominal pose
  const RoverSignals s = computeRoverSignals(system, LoadReference(), r);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(s.load_error_position[k], 1e-11);
    EXPECT_LT(s.load_error_angle[k], 1e-11);
    EXPECT_LT(s.closure_residual[k], 1e-11);
    EXPECT_LT((s.load_position.col(k) - Eigen::Vector3d(0.0, 0.0, 1.2)).norm(), 1e-11);
  }
  // Later along the reference the nominal state lags by exactly the reference's displacement.
  RunRecord later = nominalRecord(1, 8.0, Vector(r.u.col(0)));
  const RoverSignals s8 = computeRoverSignals(system, LoadReference(), later);
  EXPECT_NEAR(s8.load_error_position[1], Eigen::Vector3d(1.0, 0.5, 0.2).norm(), 1e-10);
  EXPECT_GT(s8.load_error_angle[1], 0.3);
  EXPECT_LT(s8.load_error_angle[1], 0.4);  // about sqrt(20^2 + 5^2) deg = 0.36 rad
  const std::vector<NamedValue> m = roverMetrics(s8, later);
  EXPECT_NEAR(metric(m, "load_error_position_peak").value, s8.load_error_position[1], 1e-15);
  // RMS over the N+1 = 2 samples: errors 0 and e.
  EXPECT_NEAR(metric(m, "load_error_position_rms").value,
              s8.load_error_position[1] / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(metric(m, "load_error_angle_rms").unit, "rad");
}

TEST(RoverAnalysis, LimitViolationsAreCountedWithTheWorstExcessAndItsActuator) {
  const RoverSystem& system = rover();
  RunRecord r = nominalRecord(3, 0.01, Vector::Zero(20));
  // Step 0: joint 5 of arm L 5 N m over its 100 N m limit; joint 3 of arm R exactly at its
  // limit (no violation) and just within the tolerance.
  r.u(3 + 4, 0) = -105.0;
  r.u(10 + 3 + 2, 0) = 300.0 + 1e-7;
  // Step 1: joint 1 of arm R 20 N m over (the worst), joint 7 of arm L 1 N m over.
  r.u(10 + 3 + 0, 1) = 320.0;
  r.u(3 + 6, 1) = 101.0;
  // Step 2: a rover force that needs wheel torques beyond 10 N m on rover R only.
  r.u(10 + 0, 2) = 500.0;  // F_x: each wheel about s F_x / 4 = 12.5 N m
  const RoverSignals s = computeRoverSignals(system, LoadReference(), r);
  const std::vector<NamedValue> m = roverMetrics(s, r);
  EXPECT_EQ(metric(m, "limit_violations.joint").value, 3.0);
  EXPECT_DOUBLE_EQ(metric(m, "limit_worst_excess.joint").value, 20.0);
  EXPECT_EQ(metric(m, "limit_worst_excess.joint").label,
            "worst joint-limit excess (arm R joint 1 torque)");
  EXPECT_EQ(metric(m, "limit_worst_excess.joint").unit, "N m");
  int wheel_count = 0;
  double wheel_worst = 0.0;
  for (int w = 0; w < 8; ++w) {
    for (int k = 0; k < 3; ++k) {
      const double e = std::abs(s.wheel_torque(w, k)) - 10.0;
      if (e > 1e-6) {
        ++wheel_count;
        wheel_worst = std::max(wheel_worst, e);
      }
    }
  }
  ASSERT_EQ(wheel_count, 4);  // the four wheels of rover R at step 2
  EXPECT_EQ(metric(m, "limit_violations.wheel").value, 4.0);
  EXPECT_DOUBLE_EQ(metric(m, "limit_worst_excess.wheel").value, wheel_worst);
  EXPECT_NE(metric(m, "limit_worst_excess.wheel").label.find("rover R wheel"), std::string::npos);
  // Per-joint peaks and RMS come from the record's inputs.
  EXPECT_DOUBLE_EQ(metric(m, "tau_peak.R1").value, 320.0);
  EXPECT_DOUBLE_EQ(metric(m, "tau_rms.R1").value, 320.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(metric(m, "tau_peak.L5").value, 105.0);
  EXPECT_DOUBLE_EQ(metric(m, "rover_force_peak.R").value, 500.0);
  EXPECT_DOUBLE_EQ(metric(m, "wheel_torque_peak").value, wheel_worst + 10.0);

  // Tighter custom limits count more; a looser tolerance hides the small excesses.
  RoverLimits loose;
  loose.tolerance = 2.0;
  const std::vector<NamedValue> m2 = roverMetrics(s, r, loose);
  EXPECT_EQ(metric(m2, "limit_violations.joint").value, 2.0);  // 105 and 320
  RoverLimits none;
  none.joint.fill(1e6);
  none.wheel = 1e6;
  const std::vector<NamedValue> m3 = roverMetrics(s, r, none);
  EXPECT_EQ(metric(m3, "limit_violations.joint").value, 0.0);
  EXPECT_EQ(metric(m3, "limit_worst_excess.joint").value, 0.0);
  EXPECT_EQ(metric(m3, "limit_worst_excess.joint").label, "worst joint-limit excess (none)");
}

TEST(RoverAnalysis, LimitsDefaultToTheModelParametersAndAreValidated) {
  RoverSystemParameters p;
  EXPECT_EQ(RoverLimits().joint, p.joint_torque_limit);
  EXPECT_EQ(RoverLimits().wheel, p.wheel_torque_limit);
  p.wheel_torque_limit = 7.0;
  p.joint_torque_limit[2] = 250.0;
  const RoverLimits l = RoverLimits::from(p);
  EXPECT_EQ(l.wheel, 7.0);
  EXPECT_EQ(l.joint[2], 250.0);
  RoverLimits bad;
  bad.joint[4] = 0.0;
  try {
    bad.validate();
    FAIL() << "expected octane::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint 5"), std::string::npos) << e.what();
  }
  bad = RoverLimits();
  bad.tolerance = -1.0;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(RoverAnalysis, MetricKeysAreStableAndUnique) {
  const RunRecord r = nominalRecord(2, 0.01, inputsFor(rover().nominalState(), Vector::Zero(12)));
  const RoverSignals s = computeRoverSignals(rover(), LoadReference(), r);
  const std::vector<NamedValue> m = roverMetrics(s, r);
  std::vector<std::string> keys;
  for (const auto& v : m) {
    keys.push_back(v.key);
    EXPECT_TRUE(std::isfinite(v.value)) << v.key;
    EXPECT_FALSE(v.label.empty()) << v.key;
  }
  // 14 + 14 joint torques, 4 |tau|, 8 rover, 17 wheels, 8 contact, 8 squeeze, 4 load, 4 limits,
  // 1 closure.
  EXPECT_EQ(keys.size(), 82u);
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_EQ(keys.front(), "tau_rms.L1");
  EXPECT_EQ(keys[14], "tau_peak.L1");
  for (const char* key :
       {"tau_norm_rms.R", "rover_moment_peak.L", "wheel_torque_rms.R4", "contact_moment_rms.R",
        "squeeze_moment_peak.R", "load_error_angle_peak", "closure_residual_peak"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  EXPECT_EQ(metric(m, "tau_rms.L3").unit, "N m");
  EXPECT_EQ(metric(m, "contact_force_rms.L").unit, "N");
  EXPECT_EQ(metric(m, "load_error_position_rms").unit, "m");
}

TEST(RoverAnalysis, CsvHasTheDocumentedHeaderAndOneRowPerSample) {
  const RunRecord r = nominalRecord(4, 0.01, inputsFor(rover().nominalState(), Vector::Zero(12)));
  const RoverSignals s = computeRoverSignals(rover(), LoadReference(), r);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "octane_rover_analysis_test" / "signals.csv";
  std::filesystem::remove_all(path.parent_path());
  writeRoverSignalsCsv(s, path);
  std::ifstream file(path);
  std::string header;
  std::getline(file, header);
  const std::vector<std::string> names = roverSignalsCsvHeader();
  EXPECT_EQ(names.size(), 1u + 12 + 4 + 12 + 4 + 16 + 6 + 12 + 3);
  std::string expected;
  for (const auto& n : names) expected += (expected.empty() ? "" : ",") + n;
  EXPECT_EQ(header, expected);
  EXPECT_EQ(header.rfind("t,Q_L.N_x,Q_L.N_y,Q_L.N_z,Q_L.F_x", 0), 0u);
  EXPECT_NE(header.find(",wheel_angle.R4,"), std::string::npos);
  EXPECT_NE(header.find(",squeeze_F_norm.L,"), std::string::npos);
  EXPECT_NE(header.find(",load_rz_ref,"), std::string::npos);
  int rows = 0;
  std::string line, last;
  while (std::getline(file, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), static_cast<long>(names.size() - 1));
    last = line;
  }
  EXPECT_EQ(rows, 5);
  // Full precision: the first field of the last row is t_N exactly.
  EXPECT_EQ(std::stod(last.substr(0, last.find(','))), r.t[4]);
  std::filesystem::remove_all(path.parent_path());
}

TEST(RoverAnalysis, BadRecordsAreErrorsNamingWhatIsWrong) {
  const RoverSystem& system = rover();
  const LoadReference reference;
  const RunRecord good = nominalRecord(2, 0.01, Vector::Zero(20));
  const auto expectError = [&](const RunRecord& r, const std::string& fragment) {
    try {
      (void)computeRoverSignals(system, reference, r);
      FAIL() << "expected octane::Error containing '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  RunRecord r = good;
  r.x = Matrix::Zero(4, 3);  // a double integrator's record
  expectError(r, "states");
  r = good;
  r.u = Matrix::Zero(1, 2);
  expectError(r, "inputs");
  r = good;
  r.t = Vector::Zero(2);
  expectError(r, "run record t");
  r = good;
  r.x = good.x.leftCols(2);
  expectError(r, "samples");
  r = good;
  r.u = Matrix::Zero(20, 0);
  r.x = good.x.leftCols(1);
  r.t = good.t.head(1);
  expectError(r, "no steps");
  r = good;
  r.x(5, 1) = std::nan("");
  expectError(r, "run record x");

  // Signals of one run with the record of another.
  const RoverSignals s = computeRoverSignals(system, reference, good);
  const RunRecord longer = nominalRecord(3, 0.01, Vector::Zero(20));
  EXPECT_THROW((void)roverMetrics(s, longer), Error);
  RoverSignals broken = s;
  broken.Q = Matrix::Zero(12, 1);
  EXPECT_THROW(writeRoverSignalsCsv(broken, std::filesystem::temp_directory_path() / "x.csv"),
               Error);
}

}  // namespace
}  // namespace octane::experiments
