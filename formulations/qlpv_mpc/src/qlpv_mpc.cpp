#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <omp.h>

#include "octane/core/error.hpp"

namespace octane::formulations {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

[[noreturn]] void fail(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << "QlpvMpcSettings." << field << ": expected " << expected << ", got " << got;
  throw Error(os.str());
}

bool isEquality(const ConstraintTerm& c) {
  for (int i = 0; i < c.ng(); ++i) {
    if (!(c.lower()[i] == c.upper()[i]) || !std::isfinite(c.lower()[i])) return false;
  }
  return c.ng() > 0;
}

bool isRowTerm(const ConstraintTerm& c) {
  return c.kind() == ConstraintKind::Linear || c.kind() == ConstraintKind::Nonlinear;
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

std::string controllerPrefix(const std::string& name) { return "qLPV-NMPC '" + name + "': "; }

}  // namespace

std::string_view toString(SchedulingMode mode) {
  return mode == SchedulingMode::Converged ? "converged" : "rti";
}

std::string_view toString(ColdStart start) {
  return start == ColdStart::Frozen ? "frozen" : "rollout";
}

std::string_view toString(SchedulingPoint point) {
  return point == SchedulingPoint::Midpoint ? "midpoint" : "start";
}

void QlpvMpcSettings::validate() const {
  if (mode != SchedulingMode::Converged && mode != SchedulingMode::RealTimeIteration) {
    throw Error("QlpvMpcSettings.mode: expected Converged or RealTimeIteration");
  }
  if (cold_start != ColdStart::Frozen && cold_start != ColdStart::Rollout) {
    throw Error("QlpvMpcSettings.cold_start: expected Frozen or Rollout");
  }
  if (scheduling_point != SchedulingPoint::Start && scheduling_point != SchedulingPoint::Midpoint) {
    throw Error("QlpvMpcSettings.scheduling_point: expected Start or Midpoint");
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    fail("tolerance", "a finite change > 0", tolerance);
  }
  if (max_iterations < 1) fail("max_iterations", "an integer >= 1", max_iterations);
  if (threads < 1) fail("threads", "an integer >= 1", threads);
  try {
    qp.validate();
  } catch (const Error& e) {
    throw Error(std::string("QlpvMpcSettings.qp: ") + e.what());
  }
}

void QlpvMpcController::collect(const CostSum& sum, double weight, Terms& terms,
                                int& residual_rows) {
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const CostTerm& term = sum.term(i);
    const double w = weight * sum.weight(i);
    if (const auto* nested = dynamic_cast<const CostSum*>(&term)) {
      collect(*nested, w, terms, residual_rows);
    } else if (term.isQuadratic()) {
      terms.quadratic.push_back({&term, w, term.makeWorkspace()});
    } else if (const auto* residual = dynamic_cast<const ResidualCost*>(&term)) {
      terms.residual.push_back({residual, w, residual_rows, term.makeWorkspace()});
      residual_rows += residual->nr();
    } else {
      terms.other.push_back({&term, w, term.makeWorkspace()});
    }
  }
}

solvers::LtvQpDimensions QlpvMpcController::dimensions(const OptimalControlProblem& problem,
                                                       const QlpvRealisation& realisation) {
  problem.validate();
  const std::string where = "qLPV-NMPC: ";
  if (realisation.nx() != problem.nx() || realisation.nu() != problem.nu()) {
    std::ostringstream os;
    os << where << "realisation '" << realisation.name() << "' has nx = " << realisation.nx()
       << ", nu = " << realisation.nu() << " but the problem's model '" << problem.dynamics().name()
       << "' has nx = " << problem.nx() << ", nu = " << problem.nu();
    throw Error(os.str());
  }
  solvers::LtvQpDimensions d;
  d.N = problem.horizon();
  d.nx = problem.nx();
  d.nu = problem.nu();
  Terms scratch;
  int rows = 0;
  collect(problem.stageCost(), 1.0, scratch, rows);
  if (realisation.nz() > 0 && realisation.nz() != rows) {
    std::ostringstream os;
    os << where << "realisation '" << realisation.name() << "' has nz = " << realisation.nz()
       << " outputs, expected the " << rows
       << " residual rows of the problem's ResidualCost stage terms (or nz = 0)";
    throw Error(os.str());
  }
  d.nz = rows;
  for (const auto& c : problem.stageConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) d.state_bounds = true;
    if (!isRowTerm(*c)) continue;
    (isEquality(*c) ? d.ne : d.ng) += c->ng();
  }
  for (const auto& c : problem.terminalConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) d.state_bounds = true;
    if (isRowTerm(*c)) d.ng_terminal += c->ng();
  }
  if (d.ne > d.nu) {
    std::ostringstream os;
    os << where << "the problem's stage equality constraints have " << d.ne
       << " rows, more than the " << d.nu << " inputs the structured QP allows";
    throw Error(os.str());
  }
  return d;
}

QlpvMpcController::QlpvMpcController(std::string name, const OptimalControlProblem& problem,
                                     const QlpvRealisation& realisation, QlpvMpcSettings settings,
                                     std::unique_ptr<Controller> fallback)
    : Controller(std::move(name), problem.nx(), problem.nu()),
      problem_(&problem),
      realisation_(&realisation),
      settings_((settings.validate(), std::move(settings))),
      fallback_(std::move(fallback)),
      qlpv_data_(realisation.makeData()),
      dt_(problem.dt()),
      N_(problem.horizon()),
      qp_(dimensions(problem, realisation)),
      solver_((settings_.qp_solver ? settings_.qp_solver : solvers::riccatiIpmSolverFactory())(
          qp_.dims(), settings_.qp)) {
  if (!solver_) {
    throw Error(controllerPrefix(this->name()) + "QlpvMpcSettings.qp_solver made no solver");
  }
  const int nx = problem.nx();
  const int nu = problem.nu();
  if (fallback_ && (fallback_->nx() != nx || fallback_->nu() != nu)) {
    std::ostringstream os;
    os << controllerPrefix(this->name()) << "fallback '" << fallback_->name()
       << "' has nx = " << fallback_->nx() << ", nu = " << fallback_->nu() << ", expected " << nx
       << ", " << nu;
    throw Error(os.str());
  }
  int rows = 0;
  collect(problem.stageCost(), 1.0, stage_terms_, rows);
  rows = 0;
  collect(problem.terminalCost(), 1.0, terminal_terms_, rows);
  outputs_from_realisation_ = realisation.nz() > 0;
  int g = 0;
  int e = 0;
  for (const auto& c : problem.stageConstraints()) {
    if (!isRowTerm(*c)) continue;
    const bool eq = isEquality(*c);
    stage_rows_.push_back({c.get(), eq ? e : g, eq, c->makeWorkspace(),
                           dynamic_cast<const LinearConstraint*>(c.get())});
    (eq ? e : g) += c->ng();
  }
  g = 0;
  for (const auto& c : problem.terminalConstraints()) {
    if (!isRowTerm(*c)) continue;
    terminal_rows_.push_back(
        {c.get(), g, false, c->makeWorkspace(), dynamic_cast<const LinearConstraint*>(c.get())});
    g += c->ng();
  }
  bool nonlinear_rows = false;
  for (const Row& r : stage_rows_) nonlinear_rows |= r.linear == nullptr;
  for (const Row& r : terminal_rows_) nonlinear_rows |= r.linear == nullptr;
  expand_at_nodes_ = (!outputs_from_realisation_ && !stage_terms_.residual.empty()) ||
                     !stage_terms_.other.empty() || !terminal_terms_.residual.empty() ||
                     !terminal_terms_.other.empty() || nonlinear_rows;
  watch_inputs_ = realisation.schedulesOnInput() || expand_at_nodes_;

  Y_ = Matrix::Zero(nx, N_ + 1);
  U_ = Matrix::Zero(nu, N_);
  rho_ = Matrix::Zero(realisation.nrho(), N_);
  x_ref_ = Matrix::Zero(nx, N_ + 1);
  u_ref_ = Matrix::Zero(nu, N_);
  q_base_ = Matrix::Zero(nx, N_);
  r_base_ = Matrix::Zero(nu, N_);
  q_N_base_ = Vector::Zero(nx);
  for (Vector* v : {&zero_x_, &tmp_x_}) *v = Vector::Zero(nx);
  const int lanes = std::min(settings_.threads, N_);
  for (int l = 1; l < lanes; ++l) lane_data_.push_back(realisation.makeData());
  lane_x_sched_ = Matrix::Zero(nx, lanes);
  lane_errors_.assign(static_cast<std::size_t>(lanes), nullptr);
  lane_error_stage_.assign(static_cast<std::size_t>(lanes), N_);
  for (Vector* v : {&u_scratch_, &u_guess_, &u_last_, &zero_u_, &tmp_u_}) *v = Vector::Zero(nu);
  int max_rows = 0;
  for (const Row& r : stage_rows_) max_rows = std::max(max_rows, r.term->ng());
  for (const Row& r : terminal_rows_) max_rows = std::max(max_rows, r.term->ng());
  tmp_g_ = Vector::Zero(max_rows);
  mapConstantData();
  qp_.state_names = problem.dynamics().stateNames();
  qp_.input_names = problem.dynamics().inputNames();
  // Row names from the constraint terms, so that a failure names the constraint, not its index.
  qp_.row_names.assign(static_cast<std::size_t>(qp_.dims().ng), std::string());
  qp_.equality_names.assign(static_cast<std::size_t>(qp_.dims().ne), std::string());
  qp_.terminal_row_names.assign(static_cast<std::size_t>(qp_.dims().ng_terminal), std::string());
  for (const Row& r : stage_rows_) {
    auto& names = r.equality ? qp_.equality_names : qp_.row_names;
    for (int i = 0; i < r.term->ng(); ++i) {
      names[static_cast<std::size_t>(r.row + i)] = r.term->rowName(i);
    }
  }
  for (const Row& r : terminal_rows_) {
    for (int i = 0; i < r.term->ng(); ++i) {
      qp_.terminal_row_names[static_cast<std::size_t>(r.row + i)] = r.term->rowName(i);
    }
  }
  presize(qp_.dims(), result_);
}

void QlpvMpcController::doSetSolveObserver(SolveObserver* observer) {
  observer_ = observer;
  qp_observer_ = dynamic_cast<solvers::QpObserver*>(observer);
}

// The reason of a failed sample by row name into detail_ ("infeasible: input 'force' upper bound,
// stage 3", or for a QP that stopped early the row its last iterate violates most). snprintf
// into a fixed buffer: the fallback path does not allocate either.
void QlpvMpcController::writeFailureDetail() noexcept {
  char* out = detail_.data();
  const std::size_t size = detail_.size();
  const std::string_view status = toString(result_.status);
  int n = std::snprintf(out, size, "%.*s", static_cast<int>(status.size()), status.data());
  auto used = [&] { return std::min(static_cast<std::size_t>(n < 0 ? 0 : n), size - 1); };
  if (result_.status == SolveStatus::Infeasible &&
      result_.infeasible_row.kind != solvers::QpRowId::Kind::None) {
    n += std::snprintf(out + used(), size - used(), ": ");
    qp_.writeRowName(result_.infeasible_row, out + used(), size - used());
    return;
  }
  if (result_.x.allFinite() && result_.u.allFinite()) {
    const solvers::QpViolation v = qp_.worstViolation(result_.x, result_.u);
    if (v.row.kind != solvers::QpRowId::Kind::None) {
      n += std::snprintf(out + used(), size - used(), ": worst ");
      n += static_cast<int>(qp_.writeRowName(v.row, out + used(), size - used()));
      std::snprintf(out + used(), size - used(), " (violated by %g)", v.amount);
    }
  }
}

QlpvMpcController::~QlpvMpcController() = default;

// Everything that does not change between samples: the quadratic terms' Hessians, the output
// weight, bounds and linear rows, and the names of the rows.
void QlpvMpcController::mapConstantData() {
  const auto& dims = qp_.dims();
  const int nx = dims.nx;
  const int nu = dims.nu;
  Q_ = Matrix::Zero(nx, nx);
  S_ = Matrix::Zero(nu, nx);
  R_ = Matrix::Zero(nu, nu);
  W_ = Matrix::Zero(dims.nz, dims.nz);
  Q_N_ = Matrix::Zero(nx, nx);
  for (Term& t : stage_terms_.quadratic) {
    t.term->calcDiff(zero_x_, zero_u_, zero_x_, zero_u_, *t.data);
    Q_ += t.weight * t.data->lxx;
    S_ += t.weight * t.data->lux;
    R_ += t.weight * t.data->luu;
  }
  for (const Residual& r : stage_terms_.residual) {
    W_.block(r.row, r.row, r.term->nr(), r.term->nr()) = r.weight * r.term->weight();
  }
  for (Term& t : terminal_terms_.quadratic) {
    t.term->calcDiff(zero_x_, zero_u_, zero_x_, zero_u_, *t.data);
    Q_N_ += t.weight * t.data->lxx;
  }

  const double inf = std::numeric_limits<double>::infinity();
  Vector u_lb = Vector::Constant(nu, -inf), u_ub = Vector::Constant(nu, inf);
  Vector x_lb = Vector::Constant(nx, -inf), x_ub = Vector::Constant(nx, inf);
  for (const auto& c : problem_->stageConstraints()) {
    if (c->kind() == ConstraintKind::InputBounds) {
      u_lb = u_lb.cwiseMax(c->lower());
      u_ub = u_ub.cwiseMin(c->upper());
    } else if (c->kind() == ConstraintKind::StateBounds) {
      x_lb = x_lb.cwiseMax(c->lower());
      x_ub = x_ub.cwiseMin(c->upper());
    }
  }
  Vector xN_lb = x_lb, xN_ub = x_ub;
  for (const auto& c : problem_->terminalConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) {
      xN_lb = xN_lb.cwiseMax(c->lower());
      xN_ub = xN_ub.cwiseMin(c->upper());
    }
  }
  for (int k = 0; k < N_; ++k) {
    solvers::LtvQpStage& s = qp_.stage(k);
    s.Q = Q_;
    s.S = S_;
    s.R = R_;
    s.W = W_;
    s.z_ref.setZero();
    s.u_lb = u_lb;
    s.u_ub = u_ub;
    if (dims.state_bounds) {
      s.x_lb = x_lb;
      s.x_ub = x_ub;
    }
    for (Row& r : stage_rows_) {
      if (r.linear == nullptr) continue;
      const LinearConstraint& lin = *r.linear;
      const int n = lin.ng();
      if (r.equality) {
        s.E.middleRows(r.row, n) = lin.C();
        s.F.middleRows(r.row, n) = lin.D();
        s.f.segment(r.row, n) = lin.lower();
      } else {
        s.G.middleRows(r.row, n) = lin.C();
        s.H.middleRows(r.row, n) = lin.D();
        s.d_lo.segment(r.row, n) = lin.lower();
        s.d_hi.segment(r.row, n) = lin.upper();
      }
    }
  }
  solvers::LtvQpTerminal& T = qp_.terminal();
  T.Q = Q_N_;
  if (dims.state_bounds) {
    T.x_lb = xN_lb;
    T.x_ub = xN_ub;
  }
  for (Row& r : terminal_rows_) {
    if (r.linear == nullptr) continue;
    const LinearConstraint& lin = *r.linear;
    T.G.middleRows(r.row, lin.ng()) = lin.C();
    T.d_lo.segment(r.row, lin.ng()) = lin.lower();
    T.d_hi.segment(r.row, lin.ng()) = lin.upper();
  }
  qp_.row_names.assign(static_cast<std::size_t>(dims.ng), std::string());
  qp_.equality_names.assign(static_cast<std::size_t>(dims.ne), std::string());
  for (const Row& r : stage_rows_) {
    auto& names = r.equality ? qp_.equality_names : qp_.row_names;
    for (int i = 0; i < r.term->ng(); ++i)
      names[static_cast<std::size_t>(r.row + i)] = r.term->rowName(i);
  }
  qp_.terminal_row_names.assign(static_cast<std::size_t>(dims.ng_terminal), std::string());
  for (const Row& r : terminal_rows_) {
    for (int i = 0; i < r.term->ng(); ++i) {
      qp_.terminal_row_names[static_cast<std::size_t>(r.row + i)] = r.term->rowName(i);
    }
  }
}

void QlpvMpcController::doReset(double t0, const VectorCRef& x0) {
  if (fallback_) fallback_->reset(t0, x0);
  solver_->resetWarmStart();
  have_prediction_ = false;
  have_last_input_ = false;
  samples_ = 0;
  fallbacks_ = 0;
  cap_hits_ = 0;
  cold_retries_ = 0;
  damped_steps_ = 0;
}

// The gradients of the quadratic terms at the references: a quadratic term's gradient at 0 is
// its whole linear part.
void QlpvMpcController::setReferenceTerms() {
  for (int k = 0; k < N_; ++k) {
    auto q = q_base_.col(k);
    auto r = r_base_.col(k);
    q.setZero();
    r.setZero();
    for (Term& t : stage_terms_.quadratic) {
      t.term->calcGradient(zero_x_, zero_u_, x_ref_.col(k), u_ref_.col(k), *t.data);
      q += t.weight * t.data->lx;
      r += t.weight * t.data->lu;
    }
    qp_.stage(k).q = q;
    qp_.stage(k).r = r;
  }
  q_N_base_.setZero();
  for (Term& t : terminal_terms_.quadratic) {
    t.term->calcGradient(zero_x_, zero_u_, x_ref_.col(N_), zero_u_, *t.data);
    q_N_base_ += t.weight * t.data->lx;
  }
  qp_.terminal().q = q_N_base_;
}

// No previous prediction (first sample, or after a fallback): the guess input held and rolled
// out through the realisation frozen at the measured state, so that the first scheduling is a
// trajectory the model's realisation agrees with.
void QlpvMpcController::initialGuess(double t, const VectorCRef& x,
                                     const ReferenceTrajectory& reference) {
  if (fallback_) {
    ControllerStats fallback_stats;
    fallback_->computeInput(t, x, reference, u_guess_, fallback_stats);
  } else {
    const solvers::LtvQpStage& s0 = qp_.stage(0);
    u_guess_ = u_ref_.col(0).cwiseMax(s0.u_lb).cwiseMin(s0.u_ub);
  }
  solvers::LtvQpStage& s = qp_.stage(0);
  realisation_->scheduling(x, u_guess_, rho_.col(0));
  const int nz = realisation_->nz();
  realisation_->discretise(rho_.col(0), dt_, *qlpv_data_, s.A, s.B, s.c, s.Cz.topRows(nz),
                           s.Dz.topRows(nz), s.ez.head(nz));
  Y_.col(0) = x;
  for (int k = 0; k < N_; ++k) {
    Y_.col(k + 1).noalias() = s.A * Y_.col(k);
    Y_.col(k + 1).noalias() += s.B * u_guess_;
    Y_.col(k + 1) += s.c;
    U_.col(k) = u_guess_;
  }
  frozen_build_ = settings_.cold_start == ColdStart::Frozen;
}

// The previous prediction one sample on, the measured state in front, and one more stage at the
// end: the last stage's dynamics (still in the QP) applied to the last state with the last input
// held. Repeating the last state instead would put a jump of about xdot dt into the tail, which
// the first QP of the sample would then have to remove.
void QlpvMpcController::shiftGuess(const VectorCRef& x) {
  for (int k = 0; k < N_; ++k) Y_.col(k) = result_.x.col(k + 1);
  const solvers::LtvQpStage& last = qp_.stage(N_ - 1);
  Y_.col(N_) = last.c;
  Y_.col(N_).noalias() += last.A * result_.x.col(N_);
  Y_.col(N_).noalias() += last.B * result_.u.col(N_ - 1);
  Y_.col(0) = x;
  for (int k = 0; k + 1 < N_; ++k) U_.col(k) = result_.u.col(k + 1);
  U_.col(N_ - 1) = result_.u.col(N_ - 1);
}

// Stage k's dynamics (and outputs) at rho_k from the current iterate, and the terms that are
// expanded at the iterate's nodes.
void QlpvMpcController::discretiseStages(int lane, int begin, int end) {
  const bool midpoint = settings_.scheduling_point == SchedulingPoint::Midpoint;
  const int nz_real = realisation_->nz();
  QlpvData& data = lane == 0 ? *qlpv_data_ : *lane_data_[static_cast<std::size_t>(lane - 1)];
  auto x_sched = lane_x_sched_.col(lane);
  for (int k = begin; k < end; ++k) {
    solvers::LtvQpStage& s = qp_.stage(k);
    if (midpoint) {
      x_sched = 0.5 * (Y_.col(k) + Y_.col(k + 1));
    } else {
      x_sched = Y_.col(k);
    }
    realisation_->scheduling(x_sched, U_.col(k), rho_.col(k));
    realisation_->discretise(rho_.col(k), dt_, data, s.A, s.B, s.c, s.Cz.topRows(nz_real),
                             s.Dz.topRows(nz_real), s.ez.head(nz_real));
  }
}

void QlpvMpcController::buildStages() {
  const int nz_real = realisation_->nz();
  const bool frozen = frozen_build_;
  frozen_build_ = false;
  if (!frozen) {
    const int lanes = static_cast<int>(lane_errors_.size());
    if (lanes == 1) {
      discretiseStages(0, 0, N_);
    } else {
      // Stages are handed out one at a time to whichever lane is free (a lane that wakes late
      // takes fewer); each lane computes on its own workspace, and a stage's discretisation
      // depends on its inputs alone, so the result does not depend on the lanes. An exception (a
      // non-finite scheduling variable, say) is carried out of the parallel region and the one of
      // the earliest stage is rethrown, as the sequential loop would.
      for (std::size_t l = 0; l < lane_errors_.size(); ++l) {
        lane_errors_[l] = nullptr;
        lane_error_stage_[l] = N_;
      }
#pragma omp parallel num_threads(lanes)
      {
        const auto lane = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp for schedule(dynamic, 1) nowait
        for (int k = 0; k < N_; ++k) {
          if (lane_errors_[lane]) continue;
          try {
            discretiseStages(static_cast<int>(lane), k, k + 1);
          } catch (...) {
            lane_errors_[lane] = std::current_exception();
            lane_error_stage_[lane] = k;
          }
        }
      }
      std::size_t first = 0;
      for (std::size_t l = 1; l < lane_errors_.size(); ++l) {
        if (lane_error_stage_[l] < lane_error_stage_[first]) first = l;
      }
      if (lane_errors_[first]) std::rethrow_exception(lane_errors_[first]);
    }
  }
  for (int k = 0; k < N_; ++k) {
    solvers::LtvQpStage& s = qp_.stage(k);
    if (frozen && k > 0) {
      // Cold start: stage 0 holds the discretisation at rho(x, u_guess) (initialGuess).
      const solvers::LtvQpStage& s0 = qp_.stage(0);
      rho_.col(k) = rho_.col(0);
      s.A = s0.A;
      s.B = s0.B;
      s.c = s0.c;
      s.Cz.topRows(nz_real) = s0.Cz.topRows(nz_real);
      s.Dz.topRows(nz_real) = s0.Dz.topRows(nz_real);
      s.ez.head(nz_real) = s0.ez.head(nz_real);
    }
    if (!expand_at_nodes_) continue;

    const auto xk = Y_.col(k);
    const auto uk = U_.col(k);
    if (!outputs_from_realisation_) {
      for (Residual& r : stage_terms_.residual) {
        auto& d = static_cast<ResidualCostData&>(*r.data);
        r.term->residualDiff(xk, uk, x_ref_.col(k), u_ref_.col(k), d);
        const int n = r.term->nr();
        s.Cz.middleRows(r.row, n) = d.r_x;
        s.Dz.middleRows(r.row, n) = d.r_u;
        auto ez = s.ez.segment(r.row, n);
        ez = d.r;
        ez.noalias() -= d.r_x * xk;
        ez.noalias() -= d.r_u * uk;
      }
    }
    s.Q = Q_;
    s.S = S_;
    s.R = R_;
    s.q = q_base_.col(k);
    s.r = r_base_.col(k);
    for (Term& t : stage_terms_.other) {
      CostData& d = *t.data;
      t.term->calcDiff(xk, uk, x_ref_.col(k), u_ref_.col(k), d);
      s.Q += t.weight * d.lxx;
      s.S += t.weight * d.lux;
      s.R += t.weight * d.luu;
      // q = lx - lxx x_k - lux^T u_k, r = lu - luu u_k - lux x_k
      tmp_x_ = d.lx;
      tmp_x_.noalias() -= d.lxx * xk;
      tmp_x_.noalias() -= d.lux.transpose() * uk;
      s.q += t.weight * tmp_x_;
      tmp_u_ = d.lu;
      tmp_u_.noalias() -= d.luu * uk;
      tmp_u_.noalias() -= d.lux * xk;
      s.r += t.weight * tmp_u_;
    }
    for (Row& r : stage_rows_) {
      if (r.linear != nullptr) continue;
      ConstraintData& d = *r.data;
      r.term->calcDiff(xk, uk, d);
      const int n = r.term->ng();
      // g(x, u) ~ g_k + gx (x - x_k) + gu (u - u_k): rows gx x + gu u within the shifted bounds.
      auto off = tmp_g_.head(n);
      off = d.g;
      off.noalias() -= d.gx * xk;
      off.noalias() -= d.gu * uk;
      if (r.equality) {
        s.E.middleRows(r.row, n) = d.gx;
        s.F.middleRows(r.row, n) = d.gu;
        s.f.segment(r.row, n) = r.term->lower() - off;
      } else {
        s.G.middleRows(r.row, n) = d.gx;
        s.H.middleRows(r.row, n) = d.gu;
        s.d_lo.segment(r.row, n) = r.term->lower() - off;
        s.d_hi.segment(r.row, n) = r.term->upper() - off;
      }
    }
  }
  if (!expand_at_nodes_) return;

  // Terminal terms at x_N of the iterate.
  solvers::LtvQpTerminal& T = qp_.terminal();
  const auto xN = Y_.col(N_);
  T.Q = Q_N_;
  T.q = q_N_base_;
  for (Residual& r : terminal_terms_.residual) {
    auto& d = static_cast<ResidualCostData&>(*r.data);
    r.term->residualDiff(xN, zero_u_, x_ref_.col(N_), zero_u_, d);
    // Gauss-Newton: 1/2 |r + r_x (x - x_N)|_W^2 = 1/2 x^T r_x^T W r_x x + x^T r_x^T W (r - r_x x_N)
    // + const. d.r is scratch from here on.
    d.W_rx.noalias() = r.term->weight() * d.r_x;
    T.Q.noalias() += r.weight * (d.r_x.transpose() * d.W_rx);
    d.r.noalias() -= d.r_x * xN;
    d.Wr.noalias() = r.term->weight() * d.r;
    tmp_x_.noalias() = d.r_x.transpose() * d.Wr;
    T.q += r.weight * tmp_x_;
  }
  for (Term& t : terminal_terms_.other) {
    CostData& d = *t.data;
    t.term->calcDiff(xN, zero_u_, x_ref_.col(N_), zero_u_, d);
    T.Q += t.weight * d.lxx;
    tmp_x_ = d.lx;
    tmp_x_.noalias() -= d.lxx * xN;
    T.q += t.weight * tmp_x_;
  }
  for (Row& r : terminal_rows_) {
    if (r.linear != nullptr) continue;
    ConstraintData& d = *r.data;
    r.term->calcDiff(xN, zero_u_, d);
    const int n = r.term->ng();
    auto off = tmp_g_.head(n);
    off = d.g;
    off.noalias() -= d.gx * xN;
    T.G.middleRows(r.row, n) = d.gx;
    T.d_lo.segment(r.row, n) = r.term->lower() - off;
    T.d_hi.segment(r.row, n) = r.term->upper() - off;
  }
}

void QlpvMpcController::applyFallback(double t, const VectorCRef& x,
                                      const ReferenceTrajectory& reference, VectorRef u) {
  if (fallback_) {
    ControllerStats fallback_stats;
    fallback_->computeInput(t, x, reference, u, fallback_stats);
  } else if (have_last_input_) {
    u = u_last_;
  } else {
    const solvers::LtvQpStage& s0 = qp_.stage(0);
    u = u_ref_.col(0).cwiseMax(s0.u_lb).cwiseMin(s0.u_ub);
  }
}

void QlpvMpcController::doComputeInput(double t, const VectorCRef& x,
                                       const ReferenceTrajectory& reference, VectorRef u,
                                       ControllerStats& stats) {
  const auto t_start = Clock::now();
  double model_time = 0.0;
  double solver_time = 0.0;

  for (int k = 0; k <= N_; ++k) {
    reference.evaluate(t + k * dt_, x_ref_.col(k),
                       k < N_ ? VectorRef(u_ref_.col(k)) : VectorRef(u_scratch_));
  }
  setReferenceTerms();
  qp_.x0() = x;

  if (have_prediction_) {
    shiftGuess(x);
    solver_->shiftWarmStart();
  } else {
    initialGuess(t, x, reference);
  }
  auto t_mark = Clock::now();
  model_time += seconds(t_start, t_mark);

  const int cap =
      settings_.mode == SchedulingMode::RealTimeIteration ? 1 : settings_.max_iterations;
  int iterations = 0;
  int qp_iterations = 0;
  double change = std::numeric_limits<double>::infinity();
  bool converged = false;
  bool failed = false;
  while (iterations < cap) {
    buildStages();
    const auto t_built = Clock::now();
    model_time += seconds(t_mark, t_built);
    solver_->solve(qp_, result_);
    last_solve_warm_ = settings_.qp.warm_start;
    if (result_.status != SolveStatus::Success && settings_.qp.warm_start) {
      // A warm start from a distant iterate can stall the interior point; one cold solve of the
      // same QP before the fallback.
      qp_iterations += result_.iterations + result_.discarded_factorisations;
      ++cold_retries_;
      solver_->resetWarmStart();
      solver_->solve(qp_, result_);
      last_solve_warm_ = false;
    }
    t_mark = Clock::now();
    solver_time += seconds(t_built, t_mark);
    ++iterations;
    qp_iterations += result_.iterations + result_.discarded_factorisations;
    last_qp_status_ = result_.status;
    if (result_.status != SolveStatus::Success) {
      failed = true;
      break;
    }
    const double previous = change;
    change = (result_.x - Y_).cwiseAbs().maxCoeff();
    if (watch_inputs_) change = std::max(change, (result_.u - U_).cwiseAbs().maxCoeff());
    if (iterations > 1 && change >= previous) {
      // The full step did not shrink the change (a cycle between two schedules, as a full-step
      // Newton-type iteration can show far from its fixed point): move halfway instead.
      Y_ = 0.5 * (Y_ + result_.x);
      U_ = 0.5 * (U_ + result_.u);
      ++damped_steps_;
    } else {
      Y_ = result_.x;
      U_ = result_.u;
    }
    if (change < settings_.tolerance) {
      converged = true;
      break;
    }
  }

  const int sample = samples_++;
  detail_[0] = '\0';
  if (failed) writeFailureDetail();
  const std::string_view detail(detail_.data());
  if (qp_observer_ != nullptr && (failed || observer_->wantsSample(sample))) {
    // The last QP of the sample is still in qp_ and its outcome in result_: hand both over
    // before the fallback changes anything.
    solvers::QpSolveRecord record;
    record.controller = name();
    record.sample = sample;
    record.t = t;
    record.iteration = iterations - 1;
    record.warm_started = last_solve_warm_;
    record.backend = solver_->name();
    record.qp = &qp_;
    record.settings = &solver_->settings();
    record.result = &result_;
    record.detail = detail;
    qp_observer_->onQpSolve(record);
  }
  if (failed) {
    // Documented fallback; the QP's iterate is not trusted for the next sample either: it starts
    // cold from a fresh guess.
    applyFallback(t, x, reference, u);
    solver_->resetWarmStart();
    have_prediction_ = false;
    ++fallbacks_;
    stats.status = SolveStatus::Fallback;
    stats.setDetail(detail);
    solver_time += seconds(t_mark, Clock::now());
  } else {
    u = result_.u.col(0);
    have_prediction_ = true;
    if (settings_.mode == SchedulingMode::Converged && !converged) {
      ++cap_hits_;
      stats.status = SolveStatus::MaxIterations;
    } else {
      stats.status = SolveStatus::Success;
    }
  }
  u_last_ = u;
  have_last_input_ = true;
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
