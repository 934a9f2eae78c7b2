#include "octane/experiments/rover/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Cholesky>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/metrics.hpp"
#include "octane/experiments/harness/recorder.hpp"
#include "octane/models/multibody/spatial.hpp"

namespace octane::experiments {
namespace {

namespace mb = models::multibody;

constexpr int kNx = RoverSystem::kNx;
constexpr int kNu = RoverSystem::kNu;
constexpr std::array<const char*, 2> kSide{"L", "R"};

void checkRecord(const RunRecord& r) {
  requireSize("rover analysis: run record states (rows of x)", r.nx(), kNx);
  requireSize("rover analysis: run record inputs (rows of u)", r.nu(), kNu);
  const int n = r.steps();
  if (n < 1)
    throw Error("rover analysis: run record has no steps (u has 0 columns); expected >= 1");
  requireSize("rover analysis: run record t", r.t.size(), n + 1);
  requireSize("rover analysis: run record samples (columns of x)", r.x.cols(), n + 1);
  requireFinite("rover analysis: run record t", r.t);
  requireFinite("rover analysis: run record x", r.x);
  requireFinite("rover analysis: run record u", r.u);
}

void appendNumber(std::string& out, double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  out += buffer;
}

}  // namespace

RoverSignals computeRoverSignals(const RoverSystem& system, const LoadReference& reference,
                                 const RunRecord& record) {
  checkRecord(record);
  const int n = record.steps();
  const int samples = n + 1;

  RoverSignals s;
  s.controller = record.controller;
  s.t = record.t;
  s.Q.resize(12, samples);
  s.contact_force.resize(2, samples);
  s.contact_moment.resize(2, samples);
  s.squeeze.resize(12, samples);
  s.squeeze_force.resize(2, samples);
  s.squeeze_moment.resize(2, samples);
  s.wheel_torque.resize(8, samples);
  s.wheel_angle.resize(8, samples);
  s.rover_force.resize(2, samples);
  s.rover_moment.resize(2, samples);
  s.joint_torque_norm.resize(2, samples);
  s.load_position.resize(3, samples);
  s.load_rotation.resize(3, samples);
  s.load_position_ref.resize(3, samples);
  s.load_rotation_ref.resize(3, samples);
  s.load_error_position.resize(samples);
  s.load_error_angle.resize(samples);
  s.closure_residual.resize(samples);

  auto data = system.makeData();
  Eigen::Matrix<double, 6, 12> G;
  Eigen::Matrix<double, 12, 1> Q;
  Eigen::Matrix<double, 20, 1> qdd;
  Eigen::Matrix<double, 8, 1> rates, previous_rates;
  Eigen::Matrix<double, 6, 1> closure_position, closure_velocity, closure_acceleration;
  mb::RigidMotion desired;

  for (int k = 0; k < samples; ++k) {
    const auto y = record.x.col(k);
    // No input is applied at the last sample: repeat the last one so every column is defined.
    const auto u = record.u.col(std::min(k, n - 1));

    system.forwardDynamics(y, u, *data);
    const RoverSystemTerms<double>& terms = data->terms;
    Q = terms.Q;
    s.Q.col(k) = Q;
    G.leftCols<6>() = terms.GammaT[0].transpose();
    G.rightCols<6>() = terms.GammaT[1].transpose();
    // Internal part: Q - G^+ G Q with G^+ = G^T (G G^T)^-1 (G has full row rank: GammaT_i is
    // unit lower triangular).
    const Eigen::Matrix<double, 6, 6> GGt = G * G.transpose();
    const Eigen::Matrix<double, 12, 1> internal = Q - G.transpose() * GGt.ldlt().solve(G * Q);
    s.squeeze.col(k) = internal;
    for (int i = 0; i < 2; ++i) {
      s.contact_moment(i, k) = Q.segment<3>(6 * i).norm();
      s.contact_force(i, k) = Q.segment<3>(6 * i + 3).norm();
      s.squeeze_moment(i, k) = internal.segment<3>(6 * i).norm();
      s.squeeze_force(i, k) = internal.segment<3>(6 * i + 3).norm();
      s.rover_force(i, k) = u.segment<2>(RoverSystem::roverWrench(i, 0)).norm();
      s.rover_moment(i, k) = std::abs(u(RoverSystem::roverWrench(i, 2)));
      s.joint_torque_norm(i, k) = u.segment<7>(RoverSystem::jointTorque(i, 0)).norm();
    }
    system.wheelTorques(u, s.wheel_torque.col(k));

    const Eigen::Matrix3d R = terms.load_pose.R;
    const Eigen::Vector3d p = terms.load_pose.p;
    s.load_position.col(k) = p;
    s.load_rotation.col(k) = mb::rotationLog<double>(R);
    reference.evaluate(record.t[k], desired);
    s.load_position_ref.col(k) = desired.pose.p;
    s.load_rotation_ref.col(k) = mb::rotationLog<double>(desired.pose.R);
    s.load_error_position[k] = (p - desired.pose.p).norm();
    s.load_error_angle[k] = mb::rotationLog<double>(desired.pose.R * R.transpose()).norm();

    // Overwrites data->terms (computeTerms), so it comes after every use of them above.
    qdd = terms.qdd;
    system.constraintResiduals(y, qdd, *data, closure_position, closure_velocity,
                               closure_acceleration);
    s.closure_residual[k] = closure_position.norm();

    system.wheelRates(y, rates);
    if (k == 0) {
      s.wheel_angle.col(0).setZero();
    } else {
      const double h = record.t[k] - record.t[k - 1];
      s.wheel_angle.col(k) = s.wheel_angle.col(k - 1) + 0.5 * h * (previous_rates + rates);
    }
    previous_rates = rates;
  }
  return s;
}

std::vector<std::string> roverSignalsCsvHeader() {
  std::vector<std::string> h{"t"};
  const auto wrench = [&h](const std::string& prefix) {
    for (const char* part : {"N_x", "N_y", "N_z", "F_x", "F_y", "F_z"}) h.push_back(prefix + part);
  };
  const auto pair = [&h](const std::string& prefix) {
    for (const char* side : kSide) h.push_back(prefix + side);
  };
  const auto wheels = [&h](const std::string& prefix) {
    for (const char* side : kSide) {
      for (int w = 1; w <= 4; ++w) h.push_back(prefix + side + std::to_string(w));
    }
  };
  wrench("Q_L.");
  wrench("Q_R.");
  pair("F_norm.");
  pair("N_norm.");
  wrench("squeeze_L.");
  wrench("squeeze_R.");
  pair("squeeze_F_norm.");
  pair("squeeze_N_norm.");
  wheels("wheel_torque.");
  wheels("wheel_angle.");
  pair("rover_force.");
  pair("rover_moment.");
  pair("tau_norm.");
  for (const char* suffix : {"", "_ref"}) {
    for (const char* c : {"load_x", "load_y", "load_z", "load_rx", "load_ry", "load_rz"}) {
      h.push_back(std::string(c) + suffix);
    }
  }
  h.insert(h.end(), {"load_error_position", "load_error_angle", "closure_residual"});
  return h;
}

void writeRoverSignalsCsv(const RoverSignals& s, const std::filesystem::path& path) {
  const int samples = s.samples();
  const auto checkCols = [samples](const char* what, const Matrix& m, int rows) {
    requireShape(std::string("rover signals ") + what, m, rows, samples);
  };
  checkCols("Q", s.Q, 12);
  checkCols("contact_force", s.contact_force, 2);
  checkCols("contact_moment", s.contact_moment, 2);
  checkCols("squeeze", s.squeeze, 12);
  checkCols("squeeze_force", s.squeeze_force, 2);
  checkCols("squeeze_moment", s.squeeze_moment, 2);
  checkCols("wheel_torque", s.wheel_torque, 8);
  checkCols("wheel_angle", s.wheel_angle, 8);
  checkCols("rover_force", s.rover_force, 2);
  checkCols("rover_moment", s.rover_moment, 2);
  checkCols("joint_torque_norm", s.joint_torque_norm, 2);
  checkCols("load_position", s.load_position, 3);
  checkCols("load_rotation", s.load_rotation, 3);
  checkCols("load_position_ref", s.load_position_ref, 3);
  checkCols("load_rotation_ref", s.load_rotation_ref, 3);
  requireSize("rover signals load_error_position", s.load_error_position.size(), samples);
  requireSize("rover signals load_error_angle", s.load_error_angle.size(), samples);
  requireSize("rover signals closure_residual", s.closure_residual.size(), samples);

  std::string out;
  const std::vector<std::string> header = roverSignalsCsvHeader();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i > 0) out += ',';
    out += header[i];
  }
  out += '\n';
  const std::array<const Matrix*, 15> blocks{&s.Q,
                                             &s.contact_force,
                                             &s.contact_moment,
                                             &s.squeeze,
                                             &s.squeeze_force,
                                             &s.squeeze_moment,
                                             &s.wheel_torque,
                                             &s.wheel_angle,
                                             &s.rover_force,
                                             &s.rover_moment,
                                             &s.joint_torque_norm,
                                             &s.load_position,
                                             &s.load_rotation,
                                             &s.load_position_ref,
                                             &s.load_rotation_ref};
  for (int k = 0; k < samples; ++k) {
    appendNumber(out, s.t[k]);
    for (const Matrix* m : blocks) {
      for (Eigen::Index i = 0; i < m->rows(); ++i) {
        out += ',';
        appendNumber(out, (*m)(i, k));
      }
    }
    for (const Vector* v : {&s.load_error_position, &s.load_error_angle, &s.closure_residual}) {
      out += ',';
      appendNumber(out, (*v)[k]);
    }
    out += '\n';
  }
  writeTextFile(path, out);
}

RoverLimits RoverLimits::from(const RoverSystemParameters& parameters) {
  RoverLimits l;
  l.joint = parameters.joint_torque_limit;
  l.wheel = parameters.wheel_torque_limit;
  return l;
}

void RoverLimits::validate() const {
  for (std::size_t j = 0; j < joint.size(); ++j) {
    requirePositive("RoverLimits.joint[" + std::to_string(j) + "] (joint " + std::to_string(j + 1) +
                        " torque limit)",
                    joint[j]);
  }
  requirePositive("RoverLimits.wheel", wheel);
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    std::ostringstream os;
    os << "RoverLimits.tolerance: expected a finite value >= 0, got " << tolerance;
    throw Error(os.str());
  }
}

std::vector<NamedValue> roverMetrics(const RoverSignals& s, const RunRecord& record,
                                     const RoverLimits& limits) {
  checkRecord(record);
  limits.validate();
  const int n = record.steps();
  requireSize("rover metrics: signals samples (t)", s.t.size(), n + 1);
  const auto checkRows = [n](const char* what, const Matrix& m, int rows) {
    requireShape(std::string("rover metrics: signals ") + what, m, rows, n + 1);
  };
  checkRows("contact_force", s.contact_force, 2);
  checkRows("contact_moment", s.contact_moment, 2);
  checkRows("squeeze_force", s.squeeze_force, 2);
  checkRows("squeeze_moment", s.squeeze_moment, 2);
  checkRows("wheel_torque", s.wheel_torque, 8);
  checkRows("rover_force", s.rover_force, 2);
  checkRows("rover_moment", s.rover_moment, 2);
  checkRows("joint_torque_norm", s.joint_torque_norm, 2);
  requireSize("rover metrics: signals load_error_position", s.load_error_position.size(), n + 1);
  requireSize("rover metrics: signals load_error_angle", s.load_error_angle.size(), n + 1);
  requireSize("rover metrics: signals closure_residual", s.closure_residual.size(), n + 1);

  std::vector<NamedValue> v;
  // Input-dependent signals: the N applied steps only (the last column repeats u_{N-1}).
  const auto steps = [n](const Matrix& m, int row) -> Vector {
    return m.row(row).head(n).transpose();
  };
  const auto rmsPeak = [&v](const std::string& key, const std::string& label,
                            const std::string& unit, const VectorCRef& x) {
    v.push_back({key + "_rms", "RMS " + label, unit, rms(x)});
    v.push_back({key + "_peak", "peak " + label, unit, peak(x)});
  };
  const auto rmsPeakSuffixed = [&v](const std::string& key, const std::string& suffix,
                                    const std::string& label, const std::string& unit,
                                    const VectorCRef& x) {
    v.push_back({key + "_rms." + suffix, "RMS " + label, unit, rms(x)});
    v.push_back({key + "_peak." + suffix, "peak " + label, unit, peak(x)});
  };

  // Joint torques, all RMS first then all peaks (keys tau_rms.L1.., tau_peak.L1..).
  for (const char* kind : {"rms", "peak"}) {
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 7; ++j) {
        const Vector x = record.u.row(RoverSystem::jointTorque(i, j)).transpose();
        const std::string name =
            std::string(kSide[static_cast<std::size_t>(i)]) + std::to_string(j + 1);
        const std::string label = "arm " + std::string(kSide[static_cast<std::size_t>(i)]) +
                                  " joint " + std::to_string(j + 1) + " torque";
        const bool is_rms = std::string(kind) == "rms";
        v.push_back({std::string("tau_") + kind + "." + name, (is_rms ? "RMS " : "peak ") + label,
                     "N m", is_rms ? rms(x) : peak(x)});
      }
    }
  }
  for (int i = 0; i < 2; ++i) {
    const std::string side = kSide[static_cast<std::size_t>(i)];
    rmsPeakSuffixed("tau_norm", side, "|tau| arm " + side, "N m", steps(s.joint_torque_norm, i));
  }
  for (int i = 0; i < 2; ++i) {
    const std::string side = kSide[static_cast<std::size_t>(i)];
    rmsPeakSuffixed("rover_force", side, "|(F_x, F_y)| rover " + side, "N",
                    steps(s.rover_force, i));
    rmsPeakSuffixed("rover_moment", side, "|M_z| rover " + side, "N m", steps(s.rover_moment, i));
  }
  double wheel_peak = 0.0;
  for (int i = 0; i < 2; ++i) {
    for (int w = 0; w < 4; ++w) {
      const std::string side = kSide[static_cast<std::size_t>(i)];
      const Vector x = steps(s.wheel_torque, 4 * i + w);
      rmsPeakSuffixed("wheel_torque", side + std::to_string(w + 1),
                      "rover " + side + " wheel " + std::to_string(w + 1) + " torque", "N m", x);
      wheel_peak = std::max(wheel_peak, peak(x));
    }
  }
  v.push_back({"wheel_torque_peak", "peak wheel torque (all wheels)", "N m", wheel_peak});
  for (int i = 0; i < 2; ++i) {
    const std::string side = kSide[static_cast<std::size_t>(i)];
    rmsPeakSuffixed("contact_force", side, "contact force |F_" + side + "|", "N",
                    steps(s.contact_force, i));
    rmsPeakSuffixed("contact_moment", side, "contact moment |N_" + side + "|", "N m",
                    steps(s.contact_moment, i));
  }
  for (int i = 0; i < 2; ++i) {
    const std::string side = kSide[static_cast<std::size_t>(i)];
    rmsPeakSuffixed("squeeze_force", side, "squeeze force arm " + side, "N",
                    steps(s.squeeze_force, i));
    rmsPeakSuffixed("squeeze_moment", side, "squeeze moment arm " + side, "N m",
                    steps(s.squeeze_moment, i));
  }
  // State-dependent signals: all N+1 samples.
  rmsPeak("load_error_position", "load position error", "m", s.load_error_position);
  rmsPeak("load_error_angle", "load orientation error", "rad", s.load_error_angle);

  // Actuator limits over the N applied steps.
  struct Violations {
    int count = 0;
    double worst = 0.0;
    std::string actuator = "none";
  };
  Violations joints, wheels;
  const auto consider = [&limits](Violations& out, double value, double limit,
                                  const std::string& actuator) {
    const double excess = std::abs(value) - limit;
    if (excess > limits.tolerance) {
      ++out.count;
      if (excess > out.worst) {
        out.worst = excess;
        out.actuator = actuator;
      }
    }
  };
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 2; ++i) {
      const std::string side = kSide[static_cast<std::size_t>(i)];
      for (int j = 0; j < 7; ++j) {
        consider(joints, record.u(RoverSystem::jointTorque(i, j), k),
                 limits.joint[static_cast<std::size_t>(j)],
                 "arm " + side + " joint " + std::to_string(j + 1) + " torque");
      }
      for (int w = 0; w < 4; ++w) {
        consider(wheels, s.wheel_torque(4 * i + w, k), limits.wheel,
                 "rover " + side + " wheel " + std::to_string(w + 1) + " torque");
      }
    }
  }
  v.push_back(
      {"limit_violations.joint", "joint-limit violations", "", static_cast<double>(joints.count)});
  v.push_back(
      {"limit_violations.wheel", "wheel-limit violations", "", static_cast<double>(wheels.count)});
  v.push_back({"limit_worst_excess.joint", "worst joint-limit excess (" + joints.actuator + ")",
               "N m", joints.worst});
  v.push_back({"limit_worst_excess.wheel", "worst wheel-limit excess (" + wheels.actuator + ")",
               "N m", wheels.worst});
  v.push_back(
      {"closure_residual_peak", "peak loop-closure residual", "", peak(s.closure_residual)});
  return v;
}

}  // namespace octane::experiments
