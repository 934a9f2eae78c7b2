// A planar quadrotor as an octane plug-in: the model type "planar_quadrotor", the reference
// type "quadrotor_hover", the controller type "quadrotor_pd" and the analysis of runs on the
// model (the metric "tilt_peak"). Every generic controller type (lqr, qlpv_nmpc, dms) works on
// the model too. docs/extending.md walks through this file.
//
// State x = (horizontal position y [m], height z [m], pitch angle theta [rad], their rates),
// input u = (thrust of the left rotor, thrust of the right rotor) [N], each in [0, thrust_max].
//   m y''     = -(u1 + u2) sin(theta)
//   m z''     =  (u1 + u2) cos(theta) - m g
//   I theta'' =  (u2 - u1) arm

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "octane/core/autodiff.hpp"
#include "octane/core/controller.hpp"
#include "octane/core/reference.hpp"
#include "octane/experiments/harness/plugin.hpp"

#ifndef QUADROTOR_MASS
#define QUADROTOR_MASS 0.5
#endif

namespace {

namespace ex = octane::experiments;

struct QuadrotorParameters {
  double mass = QUADROTOR_MASS;  ///< kg
  double inertia = 2.5e-3;       ///< kg m^2, about the pitch axis
  double arm = 0.2;              ///< m, rotor to centre
  double gravity = 9.81;         ///< m/s^2
};

/// The dynamics, once, on any scalar (double, or the autodiff scalar for the Jacobians).
struct QuadrotorDynamics {
  QuadrotorParameters p;
  template <class X, class U, class P, class Xdot>
  void operator()(const X& x, const U& u, const P& /*params*/, Xdot& xdot) const {
    using std::cos;
    using std::sin;
    const auto thrust = u[0] + u[1];
    xdot[0] = x[3];
    xdot[1] = x[4];
    xdot[2] = x[5];
    xdot[3] = -thrust * sin(x[2]) / p.mass;
    xdot[4] = thrust * cos(x[2]) / p.mass - p.gravity;
    xdot[5] = (u[1] - u[0]) * p.arm / p.inertia;
  }
};

QuadrotorParameters readParameters(ex::ConfigNode& table) {
  QuadrotorParameters p;
  p.mass = table.positiveNumber("mass", p.mass);
  p.inertia = table.positiveNumber("inertia", p.inertia);
  p.arm = table.positiveNumber("arm", p.arm);
  p.gravity = table.nonNegativeNumber("gravity", p.gravity);
  return p;
}

ex::ModelInstance makeQuadrotor(ex::ConfigNode& table) {
  const QuadrotorParameters p = readParameters(table);
  const double thrust_max = table.positiveNumber("thrust_max", 2.0 * p.mass * p.gravity / 2.0);
  if (2.0 * thrust_max <= p.mass * p.gravity) {
    throw table.error("thrust_max",
                      "expected more than m g / 2 = " + std::to_string(p.mass * p.gravity / 2.0) +
                          " N per rotor (the rotors could not hold it up)");
  }
  ex::ModelInstance m;
  m.model = octane::makeAutoDiffDynamics<6, 2>(
      "planar_quadrotor", QuadrotorDynamics{p},
      {"y", "z", "pitch", "y rate", "z rate", "pitch rate"}, {"left thrust", "right thrust"});
  m.state_units = {"m", "m", "rad", "m/s", "m/s", "rad/s"};
  m.input_units = {"N", "N"};
  // The rotors' limits: the plant clips to them ([plant] saturate_inputs), the generic
  // controllers take them as input bounds, the violation metrics as their default.
  m.input_lower = octane::Vector::Zero(2);
  m.input_upper = octane::Vector::Constant(2, thrust_max);
  const octane::Vector lo = m.input_lower;
  const octane::Vector hi = m.input_upper;
  m.saturate = [lo, hi](octane::VectorRef u) { u = u.cwiseMax(lo).cwiseMin(hi); };
  return m;
}

/// Hovering at a point: the state (y, z, 0, 0, 0, 0) and the thrusts that hold the model's
/// weight, computed from the model itself (its hover input is where its accelerations vanish).
std::unique_ptr<octane::ReferenceTrajectory> makeHover(ex::ConfigNode& table,
                                                       const octane::ContinuousDynamics& model) {
  if (model.nx() != 6 || model.nu() != 2) {
    throw table.error("type", "quadrotor_hover needs the planar_quadrotor model (nx = 6, nu = 2)");
  }
  const octane::Vector position = table.vector("position", 2, octane::Vector::Zero(2));
  octane::Vector x = octane::Vector::Zero(6);
  x.head(2) = position;
  // z'' = (u1 + u2) / m - g at pitch 0 is affine in the thrust: one evaluation finds it.
  auto ws = model.makeWorkspace();
  const octane::Vector zero = octane::Vector::Zero(2);
  model.calc(x, zero, *ws);
  const double minus_g = ws->f[4];
  model.calc(x, octane::Vector::Ones(2), *ws);
  const double per_newton = (ws->f[4] - minus_g) / 2.0;  // z'' per newton on each rotor
  const octane::Vector u = octane::Vector::Constant(2, -minus_g / (2.0 * per_newton));
  return std::make_unique<octane::ConstantReference>(x, u);
}

/// A hand-tuned cascade, as a baseline: the height by a PD on the total thrust, the horizontal
/// position through a pitch set-point, the pitch by a PD on the thrust difference.
class QuadrotorPd final : public octane::Controller {
 public:
  QuadrotorPd(std::string name, double kp_z, double kd_z, double kp_y, double kd_y, double kp_pitch,
              double kd_pitch)
      : Controller(std::move(name), 6, 2),
        kp_z_(kp_z),
        kd_z_(kd_z),
        kp_y_(kp_y),
        kd_y_(kd_y),
        kp_pitch_(kp_pitch),
        kd_pitch_(kd_pitch),
        x_ref_(6),
        u_ref_(2) {}

 private:
  void doReset(double /*t0*/, const octane::VectorCRef& /*x0*/) override {}
  void doComputeInput(double t, const octane::VectorCRef& x,
                      const octane::ReferenceTrajectory& reference, octane::VectorRef u,
                      octane::ControllerStats& stats) override {
    reference.evaluate(t, x_ref_, u_ref_);
    const double hover = u_ref_[0] + u_ref_[1];
    const double total = hover * (1.0 + kp_z_ * (x_ref_[1] - x[1]) - kd_z_ * x[4]);
    // y'' = -T sin(pitch) / m: a pitch down (negative) moves towards +y.
    const double pitch_ref = -(kp_y_ * (x_ref_[0] - x[0]) - kd_y_ * x[3]);
    const double difference = kp_pitch_ * (pitch_ref - x[2]) - kd_pitch_ * x[5];
    u[0] = 0.5 * (total - difference);
    u[1] = 0.5 * (total + difference);
    stats.status = octane::SolveStatus::Success;
  }

  double kp_z_, kd_z_, kp_y_, kd_y_, kp_pitch_, kd_pitch_;
  octane::Vector x_ref_, u_ref_;  // sized once: no allocation per sample
};

std::unique_ptr<octane::Controller> makePd(ex::ConfigNode& table,
                                           const ex::ControllerContext& context) {
  if (context.model.nx() != 6 || context.model.nu() != 2) {
    throw table.error("type", "quadrotor_pd needs the planar_quadrotor model (nx = 6, nu = 2)");
  }
  return std::make_unique<QuadrotorPd>(
      context.name, table.nonNegativeNumber("kp_z", 2.0), table.nonNegativeNumber("kd_z", 1.5),
      table.nonNegativeNumber("kp_y", 0.3), table.nonNegativeNumber("kd_y", 0.4),
      table.nonNegativeNumber("kp_pitch", 0.6), table.nonNegativeNumber("kd_pitch", 0.08));
}

/// The metric "tilt_peak": the largest pitch angle of a run, in degrees.
ex::Analysis makeTiltAnalysis(const octane::ContinuousDynamics& /*model*/,
                              const octane::ReferenceTrajectory& /*reference*/) {
  ex::Analysis analysis;
  analysis.metrics = {{"tilt_peak", "peak tilt", "deg", 0.0}};
  analysis.run = [](const ex::RunRecord& record, const std::filesystem::path& /*run_dir*/) {
    ex::AnalysisResult result;
    const double peak = record.x.row(2).cwiseAbs().maxCoeff() * 180.0 / M_PI;
    result.metrics = {{"tilt_peak", "peak tilt", "deg", peak}};
    return result;
  };
  return analysis;
}

}  // namespace

OCTANE_PLUGIN(registry) {
  registry.addModel("planar_quadrotor", makeQuadrotor,
                    "x = (y, z, pitch, y rate, z rate, pitch rate), u = (left, right thrust)\n"
                    "mass = " OCTANE_PLUGIN_STR(QUADROTOR_MASS) " (kg), inertia = 2.5e-3, arm = "
                    "0.2, gravity = 9.81,\nthrust_max = m g (N per rotor; the rotors' limits)\n");
  registry.addReference("quadrotor_hover", makeHover,
                        "hover at position = [y, z] ([0, 0]) with the thrusts that hold the "
                        "model's weight\n");
  registry.addController("quadrotor_pd", makePd,
                         "cascaded PD: kp_z = 2.0, kd_z = 1.5, kp_y = 0.3, kd_y = 0.4,\n"
                         "kp_pitch = 0.6, kd_pitch = 0.08\n");
  registry.addAnalysis("planar_quadrotor", makeTiltAnalysis);
}
