#include "octane/formulations/qlpv_mpc/rover_qlpv_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::formulations {

using models::multibody::RoverSystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

[[noreturn]] void fail(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << "RoverQlpvMpcSettings." << field << ": expected " << expected << ", got " << got;
  throw Error(os.str());
}

// Runs a nested validate() and prefixes its message with the field that holds it.
template <class F>
void nested(const std::string& field, F&& check) {
  try {
    check();
  } catch (const Error& e) {
    throw Error("RoverQlpvMpcSettings." + field + ": " + e.what());
  }
}

solvers::LtvQpDimensions dimensions(int horizon) {
  solvers::LtvQpDimensions d;
  d.N = horizon;
  d.nx = RoverSystem::kNx;
  d.nu = RoverSystem::kNu;
  d.nz = models::multibody::RoverQlpv::kNz;
  d.ng = 8;  // the minimum-norm wheel torques of M_L (rows 0-3) and M_R (rows 4-7)
  return d;
}

RoverAllocationSettings fallbackSettings(const RoverQlpvMpcSettings& s) {
  RoverAllocationSettings a;
  a.allocator = RoverAllocator::OcaBox;
  a.stage1 = s.fallback_stage1;
  a.weights = s.effort;
  a.joint_torque_limit = s.joint_torque_limit;
  a.wheel_torque_limit = s.wheel_torque_limit;
  return a;
}

// Presizes a QpResult so that the first solve does not allocate (solve only assigns into it).
void presize(const solvers::LtvQpDimensions& d, solvers::QpResult& r) {
  r.x = Matrix::Zero(d.nx, d.N + 1);
  r.u = Matrix::Zero(d.nu, d.N);
  r.costate = Matrix::Zero(d.nx, d.N);
  r.eq_multiplier = Matrix::Zero(d.ne, d.N);
  r.input_multiplier = Matrix::Zero(d.nu, d.N);
  r.state_multiplier = Matrix::Zero(d.nx, d.N + 1);
  r.row_multiplier = Matrix::Zero(d.ng, d.N);
  r.terminal_row_multiplier = Vector::Zero(d.ng_terminal);
}

}  // namespace

std::string_view toString(RoverSchedulingMode mode) {
  return mode == RoverSchedulingMode::Converged ? "converged" : "rti";
}

std::string_view toString(RoverSchedulingPoint point) {
  return point == RoverSchedulingPoint::Midpoint ? "midpoint" : "start";
}

void RoverTrackingWeights::validate() const {
  const std::pair<const char*, double> fields[] = {{"rover_position", rover_position},
                                                   {"joint_position", joint_position},
                                                   {"rover_velocity", rover_velocity},
                                                   {"joint_velocity", joint_velocity}};
  for (const auto& [name, v] : fields) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "RoverTrackingWeights." << name << ": expected a finite weight >= 0, got " << v;
      throw Error(os.str());
    }
  }
}

Vector RoverTrackingWeights::diagonal() const {
  Vector k(40);
  for (int i = 0; i < 2; ++i) {
    k.segment<3>(10 * i).setConstant(rover_position);
    k.segment<7>(10 * i + 3).setConstant(joint_position);
    k.segment<3>(20 + 10 * i).setConstant(rover_velocity);
    k.segment<7>(20 + 10 * i + 3).setConstant(joint_velocity);
  }
  return k;
}

void RoverQlpvMpcSettings::validate() const {
  if (horizon < 1) fail("horizon", "an integer >= 1", horizon);
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("dt", "a finite sample time > 0", dt);
  nested("tracking", [&] { tracking.validate(); });
  nested("effort", [&] { effort.validate(); });
  if (!(terminal_scale >= 0.0) || !std::isfinite(terminal_scale)) {
    fail("terminal_scale", "a finite factor >= 0", terminal_scale);
  }
  for (std::size_t j = 0; j < joint_torque_limit.size(); ++j) {
    const double v = joint_torque_limit[j];
    if (!std::isnan(v) && !(v > 0.0)) {
      fail("joint_torque_limit[" + std::to_string(j) + "]", "a limit > 0 (NaN: the model's)", v);
    }
  }
  if (!std::isnan(wheel_torque_limit) && !(wheel_torque_limit > 0.0)) {
    fail("wheel_torque_limit", "a limit > 0 (NaN: the model's)", wheel_torque_limit);
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    fail("tolerance", "a finite change > 0", tolerance);
  }
  if (max_iterations < 1) fail("max_iterations", "an integer >= 1", max_iterations);
  nested("qp", [&] { qp.validate(); });
  nested("qlpv", [&] { qlpv.validate(); });
  nested("fallback_stage1", [&] { fallback_stage1.validate(); });
}

RoverQlpvMpcController::RoverQlpvMpcController(std::string name, const RoverSystem& model,
                                               const RoverReference& reference,
                                               RoverQlpvMpcSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      model_(&model),
      settings_((settings.validate(), std::move(settings))),
      qlpv_(model, settings_.qlpv),
      qlpv_data_(qlpv_.makeData()),
      fallback_(this->name() + " fallback", model, reference.load(), fallbackSettings(settings_)),
      K_(settings_.tracking.diagonal()),
      qp_(dimensions(settings_.horizon)),
      solver_(qp_.dims(), settings_.qp),
      Y_(Matrix::Zero(RoverSystem::kNx, settings_.horizon + 1)),
      rho_(Matrix::Zero(RoverSystem::kNx, settings_.horizon)),
      y_ref_(Matrix::Zero(RoverSystem::kNx, settings_.horizon + 1)),
      u_ref_(Vector::Zero(RoverSystem::kNu)),
      u_guess_(Vector::Zero(RoverSystem::kNu)) {
  // The limits: the fallback resolved NaN to the model's values; use the same numbers.
  settings_.joint_torque_limit = fallback_.settings().joint_torque_limit;
  settings_.wheel_torque_limit = fallback_.settings().wheel_torque_limit;
  torque_map_ = model.arm(0).drive().torqueMap();  // 4 wheels (checked by the fallback)

  // H over S in the paper's order; the wrench part weighs the outputs, the rest the inputs.
  const Vector32 h = settings_.effort.matrix().diagonal();
  Vector r_diag(RoverSystem::kNu);
  RoverAllocationEquations::inputFromEffort(h, r_diag);
  const Matrix W = h.head<12>().asDiagonal();
  const Matrix R = r_diag.asDiagonal();
  const Matrix Q = K_.asDiagonal();
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < settings_.horizon; ++k) {
    solvers::LtvQpStage& s = qp_.stage(k);
    s.Q = Q;
    s.R = R;
    s.W = W;
    s.z_ref.setZero();
    s.u_lb.setConstant(-inf);
    s.u_ub.setConstant(inf);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double lim = settings_.joint_torque_limit[static_cast<std::size_t>(j)];
        s.u_lb(10 * i + 3 + j) = -lim;
        s.u_ub(10 * i + 3 + j) = lim;
      }
      s.H.block<4, 3>(4 * i, 10 * i) = torque_map_;
    }
    s.G.setZero();
    s.d_lo.setConstant(-settings_.wheel_torque_limit);
    s.d_hi.setConstant(settings_.wheel_torque_limit);
  }
  qp_.terminal().Q = settings_.terminal_scale * Q;
  for (int i = 0; i < 2; ++i) {
    const char* side = i == 0 ? "L" : "R";
    for (int j = 1; j <= 4; ++j) {
      qp_.row_names.push_back(std::string("wheel torque ") + side + std::to_string(j));
    }
  }
  qp_.input_names = model.inputNames();
  qp_.state_names = model.stateNames();
  presize(qp_.dims(), result_);
}

void RoverQlpvMpcController::doReset(double t0, const VectorCRef& x0) {
  fallback_.reset(t0, x0);
  solver_.resetWarmStart();
  have_prediction_ = false;
  samples_ = 0;
  fallbacks_ = 0;
  cap_hits_ = 0;
}

// No previous prediction (first sample, or after a fallback): rho frozen at the measured state,
// the OCA-box input held, rolled out through the discretised realisation. A consistent
// trajectory of the model, so that the first midpoint scheduling is not built on a constant
// state that the dynamics contradict.
void RoverQlpvMpcController::initialGuess(double t, const VectorCRef& x,
                                          const ReferenceTrajectory& reference) {
  ControllerStats fallback_stats;
  fallback_.computeInput(t, x, reference, u_guess_, fallback_stats);
  solvers::LtvQpStage& s = qp_.stage(0);
  qlpv_.discretise(x, settings_.dt, *qlpv_data_, s.A, s.B, s.c, s.Cz, s.Dz, s.ez);
  Y_.col(0) = x;
  for (int k = 0; k < settings_.horizon; ++k) {
    Y_.col(k + 1).noalias() = s.A * Y_.col(k);
    Y_.col(k + 1).noalias() += s.B * u_guess_;
    Y_.col(k + 1) += s.c;
  }
}

// The previous prediction one sample on, the measured state in front, and one more stage at the
// end: the last stage's dynamics (still in the QP) applied to the last state with the last input
// held. Repeating the last state instead would put a jump of about qdot dt into the tail, which
// the first QP of the sample then has to remove (its change was 5e-2 against 1e-7 converged).
void RoverQlpvMpcController::shiftGuess(const VectorCRef& x) {
  const int N = settings_.horizon;
  for (int k = 0; k < N; ++k) Y_.col(k) = result_.x.col(k + 1);
  const solvers::LtvQpStage& last = qp_.stage(N - 1);
  Y_.col(N) = last.c;
  Y_.col(N).noalias() += last.A * result_.x.col(N);
  Y_.col(N).noalias() += last.B * result_.u.col(N - 1);
  Y_.col(0) = x;
}

// Stage k's dynamics and outputs at rho_k from the current iterate Y_.
void RoverQlpvMpcController::buildStages() {
  const bool midpoint = settings_.scheduling_point == RoverSchedulingPoint::Midpoint;
  for (int k = 0; k < settings_.horizon; ++k) {
    if (midpoint) {
      rho_.col(k) = 0.5 * (Y_.col(k) + Y_.col(k + 1));
    } else {
      rho_.col(k) = Y_.col(k);
    }
    solvers::LtvQpStage& s = qp_.stage(k);
    qlpv_.discretise(rho_.col(k), settings_.dt, *qlpv_data_, s.A, s.B, s.c, s.Cz, s.Dz, s.ez);
  }
}

void RoverQlpvMpcController::doComputeInput(double t, const VectorCRef& x,
                                            const ReferenceTrajectory& reference, VectorRef u,
                                            ControllerStats& stats) {
  const int N = settings_.horizon;
  const auto t_start = Clock::now();
  double model_time = 0.0;
  double solver_time = 0.0;

  // References over the horizon and the tracking gradients q = -K y_r.
  for (int k = 0; k <= N; ++k) {
    reference.evaluate(t + k * settings_.dt, y_ref_.col(k), u_ref_);
  }
  for (int k = 0; k < N; ++k) qp_.stage(k).q = -K_.cwiseProduct(y_ref_.col(k));
  qp_.terminal().q = -settings_.terminal_scale * K_.cwiseProduct(y_ref_.col(N));
  qp_.x0() = x;

  if (have_prediction_) {
    shiftGuess(x);
    solver_.shiftWarmStart();
  } else {
    initialGuess(t, x, reference);
  }
  auto t_mark = Clock::now();
  model_time += seconds(t_start, t_mark);

  const int cap =
      settings_.mode == RoverSchedulingMode::RealTimeIteration ? 1 : settings_.max_iterations;
  int iterations = 0;
  int qp_iterations = 0;
  double change = std::numeric_limits<double>::infinity();
  bool converged = false;
  bool failed = false;
  while (iterations < cap) {
    buildStages();
    const auto t_built = Clock::now();
    model_time += seconds(t_mark, t_built);
    solver_.solve(qp_, result_);
    t_mark = Clock::now();
    solver_time += seconds(t_built, t_mark);
    ++iterations;
    qp_iterations += result_.iterations;
    last_qp_status_ = result_.status;
    if (result_.status != SolveStatus::Success) {
      failed = true;
      break;
    }
    change = (result_.x - Y_).cwiseAbs().maxCoeff();
    Y_ = result_.x;
    if (change < settings_.tolerance) {
      converged = true;
      break;
    }
  }

  ++samples_;
  if (failed) {
    // Documented fallback: the OCA-box allocation at this sample. The QP's iterate is not
    // trusted for the next sample either: it starts cold from a fresh guess.
    ControllerStats fallback_stats;
    fallback_.computeInput(t, x, reference, u, fallback_stats);
    solver_.resetWarmStart();
    have_prediction_ = false;
    ++fallbacks_;
    stats.status = SolveStatus::Fallback;
    solver_time += seconds(t_mark, Clock::now());
  } else {
    u = result_.u.col(0);
    have_prediction_ = true;
    if (settings_.mode == RoverSchedulingMode::Converged && !converged) {
      ++cap_hits_;
      stats.status = SolveStatus::MaxIterations;
    } else {
      stats.status = SolveStatus::Success;
    }
  }
  last_iterations_ = iterations;
  last_change_ = change;
  last_qp_iterations_ = qp_iterations;
  last_fallback_ = failed;
  last_model_time_ = model_time;
  last_solver_time_ = solver_time;
  stats.iterations = iterations;
  stats.residual = change;
  stats.timing.model = model_time;
  stats.timing.solver = solver_time;
}

}  // namespace octane::formulations
