#pragma once
/// @file
/// The paper's domain signals and metrics of one closed-loop run of the rover system
/// (RoverSystem, docs/experiments.md "Rover analysis"): contact wrenches and
/// their internal (squeeze) part, wheel torques and angles, rover wrench and joint-torque norms,
/// load pose tracking error and loop-closure drift, and the metrics of docs/system.md section 5.
/// Post-processing: these functions allocate and are not meant for the control loop.
/// @code
///   const RunRecord& run = runner.run();
///   RoverSignals s = computeRoverSignals(system, load_reference, run);
///   writeRoverSignalsCsv(s, "results/paper/OCA/signals.csv");
///   metrics.extra = roverMetrics(s, run, RoverLimits::from(system.parameters()));
/// @endcode

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "octane/core/types.hpp"
#include "octane/experiments/harness/run_metrics.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/experiments/rover/load_reference.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

/// Derived signals of one rover run, one column per sample k = 0..N (t_k = record.t[k]).
///
/// Input-dependent signals (Q, squeeze, wheel torques, rover wrench and joint-torque norms) use
/// the input applied from t_k, u_k; at the last sample, where no input is applied, they repeat
/// u_{N-1} (so every column is finite; metrics ignore that column). Two-row matrices are
/// (L; R). Wrenches are ordered (moment; force) in world axes, Q_i the wrench end-effector i
/// applies to the load about its grasp point (RoverSystem::forwardDynamics at (x_k, u_k)).
struct RoverSignals {
  std::string controller;  ///< the run's controller name
  Vector t;                ///< N+1, s
  Matrix Q;                ///< 12 x N+1: (N_L, F_L, N_R, F_R), N m and N
  Matrix contact_force;    ///< 2 x N+1: |F_i|, N
  Matrix contact_moment;   ///< 2 x N+1: |N_i|, N m
  /// 12 x N+1: internal part (I - G^+ G) Q of Q, G = [GammaT_L^T, GammaT_R^T] the 6 x 12 grasp
  /// map (load wrench at the CoM = G Q) and G^+ its unweighted pseudo-inverse: the part of the
  /// contact wrenches that squeezes the load without moving it.
  Matrix squeeze;
  Matrix squeeze_force;   ///< 2 x N+1: |force part of squeeze_i|, N
  Matrix squeeze_moment;  ///< 2 x N+1: |moment part of squeeze_i|, N m
  Matrix wheel_torque;    ///< 8 x N+1: minimum-norm wheel torques L1..L4, R1..R4, N m
  /// 8 x N+1: wheel angles, rad, the trapezoid-rule integral of RoverSystem::wheelRates(x_k)
  /// from 0 at t_0.
  Matrix wheel_angle;
  Matrix rover_force;          ///< 2 x N+1: |(F_x, F_y)| of rover i's input, N
  Matrix rover_moment;         ///< 2 x N+1: |M_z| of rover i's input, N m
  Matrix joint_torque_norm;    ///< 2 x N+1: |tau_i| (7 joints of arm i), N m
  Matrix load_position;        ///< 3 x N+1: load CoM in the world (through grasp L), m
  Matrix load_rotation;        ///< 3 x N+1: load orientation as a rotation vector, rad
  Matrix load_position_ref;    ///< 3 x N+1: LoadReference position at t_k, m
  Matrix load_rotation_ref;    ///< 3 x N+1: LoadReference orientation (rotation vector), rad
  Vector load_error_position;  ///< N+1: |p - p_d|, m
  Vector load_error_angle;     ///< N+1: angle of log(R_d R^T), rad (in [0, pi])
  /// N+1: norm of the position-level loop-closure residual of grasp R (rotation vector, rad, and
  /// position, m, stacked: RoverSystem::constraintResiduals).
  Vector closure_residual;

  int samples() const noexcept { return static_cast<int>(t.size()); }
};

/// Computes every signal of a rover run. The record must be the rover system's: nx = 40,
/// nu = 20, at least one step, t of size N+1, x with N+1 columns, all finite. Throws
/// octane::Error naming what does not fit (or from the model, e.g. at a singular grasp).
RoverSignals computeRoverSignals(const RoverSystem& system, const LoadReference& reference,
                                 const RunRecord& record);

/// One CSV row per sample ("%.17g"), header:
/// t, Q_L.N_x, Q_L.N_y, Q_L.N_z, Q_L.F_x, Q_L.F_y, Q_L.F_z, Q_R.N_x .. Q_R.F_z,
/// F_norm.L, F_norm.R, N_norm.L, N_norm.R, squeeze_L.N_x .. squeeze_R.F_z,
/// squeeze_F_norm.L, squeeze_F_norm.R, squeeze_N_norm.L, squeeze_N_norm.R,
/// wheel_torque.L1 .. wheel_torque.L4, wheel_torque.R1 .. wheel_torque.R4,
/// wheel_angle.L1 .. wheel_angle.R4, rover_force.L, rover_force.R, rover_moment.L,
/// rover_moment.R, tau_norm.L, tau_norm.R, load_x, load_y, load_z, load_rx, load_ry, load_rz,
/// load_x_ref .. load_rz_ref, load_error_position, load_error_angle, closure_residual.
/// Creates parent folders; throws octane::Error if the file cannot be written.
void writeRoverSignalsCsv(const RoverSignals& signals, const std::filesystem::path& path);

/// The column names writeRoverSignalsCsv writes, in order.
std::vector<std::string> roverSignalsCsvHeader();

/// Actuator limits the violation metrics compare against (symmetric: |value| <= limit).
struct RoverLimits {
  /// Joint torque limits of joints 1..7 (both arms), N m.
  std::array<double, 7> joint = RoverSystemParameters().joint_torque_limit;
  double wheel = RoverSystemParameters().wheel_torque_limit;  ///< N m
  /// Excess (N m) a value may have before it counts as a violation: bound-constrained solvers
  /// meet a limit only to their tolerance.
  double tolerance = 1e-6;

  /// The limits of a parameter set (joint_torque_limit, wheel_torque_limit).
  static RoverLimits from(const RoverSystemParameters& parameters);
  /// Throws octane::Error naming the first limit that is not positive and finite, or a
  /// tolerance that is negative or not finite.
  void validate() const;
};

/// The metrics of docs/system.md section 5 for one rover run, as named values in a stable order
/// (append them to RunMetrics::extra). RMS and peak (max |.|) are over the N steps k = 0..N-1
/// for input-dependent signals and over the N+1 samples for state-dependent ones (load error,
/// closure residual). Keys, A in {L, R}, j = 1..7, w = 1..4:
/// - tau_rms.Aj, tau_peak.Aj (N m): each joint torque (from record.u)
/// - tau_norm_rms.A, tau_norm_peak.A (N m): |tau| per arm
/// - rover_force_rms.A, rover_force_peak.A (N), rover_moment_rms.A, rover_moment_peak.A (N m)
/// - wheel_torque_rms.Aw, wheel_torque_peak.Aw, wheel_torque_peak (N m; the last over all 8)
/// - contact_force_rms.A, contact_force_peak.A (N), contact_moment_rms.A,
///   contact_moment_peak.A (N m)
/// - squeeze_force_rms.A, squeeze_force_peak.A (N), squeeze_moment_rms.A,
///   squeeze_moment_peak.A (N m)
/// - load_error_position_rms, load_error_position_peak (m), load_error_angle_rms,
///   load_error_angle_peak (rad)
/// - limit_violations.joint, limit_violations.wheel: number of (step, actuator) pairs with
///   |value| > limit + tolerance
/// - limit_worst_excess.joint, limit_worst_excess.wheel (N m): the largest |value| - limit among
///   the violations (0 if none); the label names the actuator, e.g.
///   "worst joint-limit excess (arm R joint 3 torque)"
/// - closure_residual_peak (unit ""; rad and m stacked)
/// Throws octane::Error if signals and record do not belong together or the limits are invalid.
std::vector<NamedValue> roverMetrics(const RoverSignals& signals, const RunRecord& record,
                                     const RoverLimits& limits = {});

}  // namespace octane::experiments
