#include "octane/formulations/multiple_shooting.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"

namespace octane::formulations {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool isBoundTerm(const ConstraintTerm& c) {
  return c.kind() == ConstraintKind::StateBounds || c.kind() == ConstraintKind::InputBounds;
}

}  // namespace

/// x' = s f(x, u, p_model) with integrator parameters (u, [T]): s = T under time scaling, 1
/// otherwise. The model's own parameters are the OCP's and are held fixed.
class MultipleShootingNlp::ShootingOde final : public OdeSystem {
 public:
  ShootingOde(const ContinuousDynamics& model, const Vector& params, bool free_time)
      : model_(model), params_(params), nu_(model.nu()), free_time_(free_time),
        ws_(model.makeWorkspace()) {}

  int nx() const override { return model_.nx(); }
  int np() const override { return nu_ + (free_time_ ? 1 : 0); }
  bool hasJacobians() const override { return true; }

  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    model_.calc(x, p.head(nu_), params_, *ws_);
    xdot = scale(p) * ws_->f;
  }

  void jacobians(double, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    model_.calcDiff(x, p.head(nu_), params_, *ws_);
    const double s = scale(p);
    J_x = s * ws_->fx;
    J_p.leftCols(nu_) = s * ws_->fu;
    if (free_time_) J_p.col(nu_) = ws_->f;
  }

 private:
  double scale(const VectorCRef& p) const { return free_time_ ? p[nu_] : 1.0; }

  const ContinuousDynamics& model_;
  const Vector& params_;
  int nu_;
  bool free_time_;
  std::unique_ptr<DynamicsData> ws_;
};

void MultipleShootingSettings::validate() const {
  if (!(final_time_weight >= 0.0) || !std::isfinite(final_time_weight)) {
    throw Error("MultipleShootingSettings.final_time_weight: expected a finite number >= 0, got " +
                std::to_string(final_time_weight));
  }
  requirePositive("MultipleShootingSettings.min_final_time", min_final_time);
  requirePositive("MultipleShootingSettings.max_final_time", max_final_time);
  if (min_final_time > max_final_time) {
    throw Error("MultipleShootingSettings: expected min_final_time <= max_final_time, got " +
                std::to_string(min_final_time) + " > " + std::to_string(max_final_time));
  }
  if (free_final_time &&
      !(initial_final_time >= min_final_time && initial_final_time <= max_final_time)) {
    throw Error("MultipleShootingSettings.initial_final_time: expected a value in [" +
                std::to_string(min_final_time) + ", " + std::to_string(max_final_time) +
                "], got " + std::to_string(initial_final_time));
  }
}

int MultipleShootingNlp::countVariables(const OptimalControlProblem& ocp,
                                        const MultipleShootingSettings& s) {
  s.validate();
  ocp.validate();
  return ocp.horizon() * (ocp.nx() + ocp.nu()) + ocp.nx() + (s.free_final_time ? 1 : 0);
}

int MultipleShootingNlp::countConstraints(const OptimalControlProblem& ocp) {
  int path = 0;
  for (const auto& c : ocp.stageConstraints()) {
    if (!isBoundTerm(*c)) path += c->ng();
  }
  int terminal = 0;
  for (const auto& c : ocp.terminalConstraints()) {
    if (!isBoundTerm(*c)) terminal += c->ng();
  }
  return ocp.horizon() * (path + ocp.nx()) + terminal;
}

MultipleShootingNlp::MultipleShootingNlp(const OptimalControlProblem& ocp,
                                         const MultipleShootingSettings& settings,
                                         IntegratorFactory integrator)
    : NlpProblem("multiple shooting (" + ocp.dynamics().name() + ")",
                 countVariables(ocp, settings), countConstraints(ocp)),
      ocp_(&ocp),
      settings_(settings),
      N_(ocp.horizon()),
      nx_(ocp.nx()),
      nu_(ocp.nu()),
      np_(ocp.nu() + (settings.free_final_time ? 1 : 0)),
      node_vars_(ocp.nx() + ocp.nu()) {
  path_rows_ = 0;
  int jac = 0;
  for (const auto& c : ocp.stageConstraints()) {
    if (isBoundTerm(*c)) continue;
    path_terms_.push_back({c.get(), false, path_rows_, jac});
    path_rows_ += c->ng();
    jac += c->ng() * (nx_ + (c->dependsOnInput() ? nu_ : 0));
  }
  node_rows_ = path_rows_ + nx_;
  jac_node_ = jac + nx_ * nx_ + nx_ * nu_ + nx_ + (settings_.free_final_time ? nx_ : 0);
  int row = N_ * node_rows_;
  jac = N_ * jac_node_;
  for (const auto& c : ocp.terminalConstraints()) {
    if (isBoundTerm(*c)) continue;
    path_terms_.push_back({c.get(), true, row, jac});
    row += c->ng();
    jac += c->ng() * nx_;
  }
  for (const PathTerm& t : path_terms_) constraint_data_.push_back(t.term->makeWorkspace());

  ode_ = std::make_unique<ShootingOde>(ocp.dynamics(), ocp.parameters(), settings_.free_final_time);
  if (!integrator) integrator = rk4Integrator();
  integrator_ = integrator(*ode_);
  if (!integrator_) throw Error("multiple shooting: the integrator factory returned no integrator");
  if (integrator_->nx() != nx_ || integrator_->np() != np_) {
    throw Error("multiple shooting: integrator '" + std::string(integrator_->name()) +
                "' was made for (nx, np) = (" + std::to_string(integrator_->nx()) + ", " +
                std::to_string(integrator_->np()) + "), expected (" + std::to_string(nx_) + ", " +
                std::to_string(np_) + ")");
  }
  if (!integrator_->supportsSensitivities()) {
    throw Error("multiple shooting: integrator '" + std::string(integrator_->name()) +
                "' does not support forward sensitivities (the continuity Jacobian needs them)");
  }
  x_ref_ = Matrix::Zero(nx_, N_ + 1);
  u_ref_ = Matrix::Zero(nu_, N_);
  stage_data_ = ocp.stageCost().makeWorkspace();
  terminal_data_ = ocp.terminalCost().makeWorkspace();
  zero_u_ = Vector::Zero(nu_);
  x_work_ = Vector::Zero(nx_);
  p_work_ = Vector::Zero(np_);
  phi_ = Matrix::Zero(nx_, N_);
  S_x_ = Matrix::Zero(nx_, nx_ * N_);
  S_p_ = Matrix::Zero(nx_, np_ * N_);
  S_x_work_ = Matrix::Zero(nx_, nx_);
  S_p_work_ = Matrix::Zero(nx_, np_);
  w_work_ = Vector::Zero(nx_ + np_);
  G_plus_ = Vector::Zero(nx_ + np_);
  G_minus_ = Vector::Zero(nx_ + np_);
  H_block_ = Matrix::Zero(nx_ + np_, nx_ + np_);
  H_term_ = Matrix::Zero(nx_ + nu_, nx_ + nu_);
  H_node_ = Matrix::Zero(nx_ + nu_, nx_ + nu_);
  H_final_ = Matrix::Zero(nx_, nx_);
  w0_work_ = Vector::Zero(nx_ + np_);
  mu_work_ = Vector::Zero(nx_);
  buildBoundsAndPattern();
}

MultipleShootingNlp::~MultipleShootingNlp() = default;

int MultipleShootingNlp::stateIndex(int k) const {
  if (k < 0 || k > N_) throw Error("multiple shooting: state node " + std::to_string(k) + " outside [0, N]");
  return k * node_vars_;
}

int MultipleShootingNlp::inputIndex(int k) const {
  if (k < 0 || k >= N_) throw Error("multiple shooting: input node " + std::to_string(k) + " outside [0, N)");
  return k * node_vars_ + nx_;
}

int MultipleShootingNlp::finalTimeIndex() const {
  if (!settings_.free_final_time) throw Error("multiple shooting: the final time is not a variable");
  return N_ * node_vars_ + nx_;
}

double MultipleShootingNlp::intervalEnd() const {
  return settings_.free_final_time ? 1.0 / N_ : ocp_->dt();
}

void MultipleShootingNlp::buildBoundsAndPattern() {
  const double inf = std::numeric_limits<double>::infinity();
  Vector lower = Vector::Constant(n(), -inf);
  Vector upper = Vector::Constant(n(), inf);
  auto intersect = [&](const ConstraintTerm& c, int start, int node) {
    for (int i = 0; i < c.ng(); ++i) {
      lower[start + i] = std::max(lower[start + i], c.lower()[i]);
      upper[start + i] = std::min(upper[start + i], c.upper()[i]);
      if (lower[start + i] > upper[start + i]) {
        throw Error("multiple shooting: bounds '" + c.rowName(i) + "' at node " +
                    std::to_string(node) + " leave an empty interval with the other bounds");
      }
    }
  };
  for (const auto& c : ocp_->stageConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) {
      for (int k = 1; k <= N_; ++k) intersect(*c, stateIndex(k), k);
    } else if (c->kind() == ConstraintKind::InputBounds) {
      for (int k = 0; k < N_; ++k) intersect(*c, inputIndex(k), k);
    }
  }
  for (const auto& c : ocp_->terminalConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) intersect(*c, stateIndex(N_), N_);
  }
  Vector guess = Vector::Zero(n());
  if (settings_.free_final_time) {
    lower[finalTimeIndex()] = settings_.min_final_time;
    upper[finalTimeIndex()] = settings_.max_final_time;
    guess[finalTimeIndex()] = settings_.initial_final_time;
  }
  // Zero lies outside some bounds (e.g. a mass in [0.6, 1]): start from its projection.
  guess = guess.cwiseMin(upper).cwiseMax(lower);
  setVariableBounds(lower, upper);
  setInitialGuess(guess);

  // Constraint bounds: general terms as declared, continuity rows = 0.
  Vector g_lower = Vector::Zero(m());
  Vector g_upper = Vector::Zero(m());
  for (const PathTerm& t : path_terms_) {
    const int nodes = t.terminal ? 1 : N_;
    for (int k = 0; k < nodes; ++k) {
      g_lower.segment(t.row + k * node_rows_, t.term->ng()) = t.term->lower();
      g_upper.segment(t.row + k * node_rows_, t.term->ng()) = t.term->upper();
    }
  }
  setConstraintBounds(g_lower, g_upper);

  // The pattern, in exactly the order doJacobianValues() writes values.
  SparsityPattern p;
  for (int k = 0; k < N_; ++k) {
    const int r0 = k * node_rows_;
    for (const PathTerm& t : path_terms_) {
      if (t.terminal) continue;
      const int ng = t.term->ng();
      for (int j = 0; j < nx_; ++j) {
        for (int i = 0; i < ng; ++i) p.add(r0 + t.row + i, stateIndex(k) + j);
      }
      if (t.term->dependsOnInput()) {
        for (int j = 0; j < nu_; ++j) {
          for (int i = 0; i < ng; ++i) p.add(r0 + t.row + i, inputIndex(k) + j);
        }
      }
    }
    const int rc = r0 + path_rows_;
    for (int j = 0; j < nx_; ++j) {
      for (int i = 0; i < nx_; ++i) p.add(rc + i, stateIndex(k) + j);
    }
    for (int j = 0; j < nu_; ++j) {
      for (int i = 0; i < nx_; ++i) p.add(rc + i, inputIndex(k) + j);
    }
    for (int i = 0; i < nx_; ++i) p.add(rc + i, stateIndex(k + 1) + i);
    if (settings_.free_final_time) {
      for (int i = 0; i < nx_; ++i) p.add(rc + i, finalTimeIndex());
    }
  }
  for (const PathTerm& t : path_terms_) {
    if (!t.terminal) continue;
    for (int j = 0; j < nx_; ++j) {
      for (int i = 0; i < t.term->ng(); ++i) p.add(t.row + i, stateIndex(N_) + j);
    }
  }
  setJacobianPattern(std::move(p));

  if (settings_.finite_difference_hessian) {
    // Lower triangle: per node the (x_k, u_k) block (contiguous in z), then the T row of that
    // node; then the x_N block; then (T, T). doHessianValues() writes in this order.
    SparsityPattern h;
    for (int k = 0; k < N_; ++k) {
      const int v0 = stateIndex(k);
      for (int j = 0; j < node_vars_; ++j) {
        for (int i = j; i < node_vars_; ++i) h.add(v0 + i, v0 + j);
      }
      if (settings_.free_final_time) {
        for (int j = 0; j < node_vars_; ++j) h.add(finalTimeIndex(), v0 + j);
      }
    }
    for (int j = 0; j < nx_; ++j) {
      for (int i = j; i < nx_; ++i) h.add(stateIndex(N_) + i, stateIndex(N_) + j);
    }
    if (settings_.free_final_time) h.add(finalTimeIndex(), finalTimeIndex());
    setHessianPattern(std::move(h));
  }
}

void MultipleShootingNlp::setInitialState(const VectorCRef& x0) {
  requireSize("multiple shooting: initial state", x0.size(), nx_);
  requireFinite("multiple shooting: initial state", x0);
  setVariableBounds(0, x0, x0);
  Vector guess = initialGuess();
  guess.head(nx_) = x0;
  setInitialGuess(guess);
}

void MultipleShootingNlp::setReferences(const MatrixCRef& X_ref, const MatrixCRef& U_ref) {
  // Check both before changing either, so a failed call keeps the previous references.
  auto check = [](const char* what, const MatrixCRef& R, int rows, int nodes) {
    if (R.rows() != rows || (R.cols() != nodes && R.cols() != 1)) {
      throw Error(std::string("multiple shooting: setReferences: ") + what + " is " +
                  std::to_string(R.rows()) + " x " + std::to_string(R.cols()) + ", expected " +
                  std::to_string(rows) + " x " + std::to_string(nodes) + " or " +
                  std::to_string(rows) + " x 1 (held)");
    }
    requireFinite(std::string("multiple shooting: setReferences: ") + what, R);
  };
  check("X_ref", X_ref, nx_, N_ + 1);
  check("U_ref", U_ref, nu_, N_);
  if (X_ref.cols() == 1) {
    x_ref_.colwise() = X_ref.col(0);
  } else {
    x_ref_ = X_ref;
  }
  if (U_ref.cols() == 1) {
    u_ref_.colwise() = U_ref.col(0);
  } else {
    u_ref_ = U_ref;
  }
}

void MultipleShootingNlp::setInitialTrajectory(const MatrixCRef& X, const MatrixCRef& U, double T) {
  requireShape("multiple shooting: initial state trajectory X", X, nx_, N_ + 1);
  requireShape("multiple shooting: initial input trajectory U", U, nu_, N_);
  requireFinite("multiple shooting: initial state trajectory X", X);
  requireFinite("multiple shooting: initial input trajectory U", U);
  Vector guess(n());
  for (int k = 0; k < N_; ++k) {
    guess.segment(stateIndex(k), nx_) = X.col(k);
    guess.segment(inputIndex(k), nu_) = U.col(k);
  }
  guess.segment(stateIndex(N_), nx_) = X.col(N_);
  if (settings_.free_final_time) {
    if (!(T >= settings_.min_final_time && T <= settings_.max_final_time)) {
      throw Error("multiple shooting: initial final time T = " + std::to_string(T) +
                  " outside [min_final_time, max_final_time]");
    }
    guess[finalTimeIndex()] = T;
  }
  setInitialGuess(guess);
}

void MultipleShootingNlp::setInitialGuessBySimulation(const MatrixCRef& U, double T) {
  requireShape("multiple shooting: initial input trajectory U", U, nu_, N_);
  requireFinite("multiple shooting: initial input trajectory U", U);
  Matrix X(nx_, N_ + 1);
  X.col(0) = initialGuess().head(nx_);
  for (int k = 0; k < N_; ++k) {
    x_work_ = X.col(k);
    p_work_.head(nu_) = U.col(k);
    if (settings_.free_final_time) p_work_[nu_] = T;
    flow(x_work_, p_work_);
    X.col(k + 1) = x_work_;
  }
  setInitialTrajectory(X, U, T);
}

Matrix MultipleShootingNlp::states(const VectorCRef& z) const {
  requireSize("multiple shooting: z", z.size(), n());
  Matrix X(nx_, N_ + 1);
  for (int k = 0; k <= N_; ++k) X.col(k) = z.segment(stateIndex(k), nx_);
  return X;
}

Matrix MultipleShootingNlp::inputs(const VectorCRef& z) const {
  requireSize("multiple shooting: z", z.size(), n());
  Matrix U(nu_, N_);
  for (int k = 0; k < N_; ++k) U.col(k) = z.segment(inputIndex(k), nu_);
  return U;
}

double MultipleShootingNlp::finalTime(const VectorCRef& z) const {
  requireSize("multiple shooting: z", z.size(), n());
  return settings_.free_final_time ? z[finalTimeIndex()] : N_ * ocp_->dt();
}

void MultipleShootingNlp::shift(NlpResult& result) {
  requireSize("multiple shooting shift: result.x", result.x.size(), n());
  // Forward copies in place (destination before source), element by element on purpose.
  auto shiftVector = [&](Vector& v, int block, int blocks_moved_end) {
    for (int i = 0; i < blocks_moved_end; ++i) v[i] = v[i + block];
  };
  // x_0..x_{N-1} and u_0..u_{N-2} move one node; u_{N-1}, x_N (and T) are repeated.
  const int moved = (N_ - 1) * node_vars_ + nx_;
  shiftVector(result.x, node_vars_, moved);
  if (result.has_multipliers && result.z_lower.size() == n() && result.lambda.size() == m()) {
    shiftVector(result.z_lower, node_vars_, moved);
    shiftVector(result.z_upper, node_vars_, moved);
    shiftVector(result.lambda, node_rows_, (N_ - 1) * node_rows_);
  }
  // Keep the shifted guess inside the bounds (x_0's bounds still hold the previous state).
  Vector guess = result.x.cwiseMax(variableLower()).cwiseMin(variableUpper());
  guess.head(nx_) = result.x.head(nx_);
  setInitialGuess(guess);
}

void MultipleShootingNlp::doNewPoint(const VectorCRef&) {
  values_valid_ = false;
  sensitivities_valid_ = false;
}

void MultipleShootingNlp::flow(VectorRef x, const VectorCRef& p) {
  integrator_->integrate(0.0, intervalEnd(), x, p);
}

void MultipleShootingNlp::flowWithSensitivities(VectorRef x, const VectorCRef& p, MatrixRef S_x,
                                                MatrixRef S_p) {
  integrator_->integrateWithSensitivities(0.0, intervalEnd(), x, p, S_x, S_p);
}

void MultipleShootingNlp::integrateValues(const VectorCRef& z) {
  const auto t0 = Clock::now();
  for (int k = 0; k < N_; ++k) {
    x_work_ = z.segment(stateIndex(k), nx_);
    p_work_.head(nu_) = z.segment(inputIndex(k), nu_);
    if (settings_.free_final_time) p_work_[nu_] = z[finalTimeIndex()];
    flow(x_work_, p_work_);
    phi_.col(k) = x_work_;
  }
  values_valid_ = true;
  addIntegrationTime(secondsSince(t0), false);
}

void MultipleShootingNlp::integrateSensitivities(const VectorCRef& z) {
  const auto t0 = Clock::now();
  for (int k = 0; k < N_; ++k) {
    x_work_ = z.segment(stateIndex(k), nx_);
    p_work_.head(nu_) = z.segment(inputIndex(k), nu_);
    if (settings_.free_final_time) p_work_[nu_] = z[finalTimeIndex()];
    flowWithSensitivities(x_work_, p_work_, S_x_.middleCols(k * nx_, nx_),
                          S_p_.middleCols(k * np_, np_));
    phi_.col(k) = x_work_;
  }
  values_valid_ = true;
  sensitivities_valid_ = true;
  addIntegrationTime(secondsSince(t0), true);
}

double MultipleShootingNlp::doObjective(const VectorCRef& z) {
  double f = 0.0;
  for (int k = 0; k < N_; ++k) {
    ocp_->stageCost().calc(z.segment(stateIndex(k), nx_), z.segment(inputIndex(k), nu_),
                           x_ref_.col(k), u_ref_.col(k), *stage_data_);
    f += stage_data_->value;
  }
  ocp_->terminalCost().calc(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_),
                            zero_u_, *terminal_data_);
  f += terminal_data_->value;
  if (settings_.free_final_time) f += settings_.final_time_weight * z[finalTimeIndex()];
  return f;
}

void MultipleShootingNlp::doGradient(const VectorCRef& z, VectorRef grad) {
  grad.setZero();
  for (int k = 0; k < N_; ++k) {
    ocp_->stageCost().calcDiff(z.segment(stateIndex(k), nx_), z.segment(inputIndex(k), nu_),
                               x_ref_.col(k), u_ref_.col(k), *stage_data_);
    grad.segment(stateIndex(k), nx_) = stage_data_->lx;
    grad.segment(inputIndex(k), nu_) = stage_data_->lu;
  }
  ocp_->terminalCost().calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_),
                                zero_u_, *terminal_data_);
  grad.segment(stateIndex(N_), nx_) = terminal_data_->lx;
  if (settings_.free_final_time) grad[finalTimeIndex()] = settings_.final_time_weight;
}

void MultipleShootingNlp::doConstraints(const VectorCRef& z, VectorRef g) {
  if (!values_valid_) integrateValues(z);
  for (int k = 0; k < N_; ++k) {
    const int r0 = k * node_rows_;
    for (std::size_t c = 0; c < path_terms_.size(); ++c) {
      const PathTerm& t = path_terms_[c];
      if (t.terminal) continue;
      t.term->calc(z.segment(stateIndex(k), nx_), z.segment(inputIndex(k), nu_),
                   *constraint_data_[c]);
      g.segment(r0 + t.row, t.term->ng()) = constraint_data_[c]->g;
    }
    g.segment(r0 + path_rows_, nx_) = z.segment(stateIndex(k + 1), nx_) - phi_.col(k);
  }
  for (std::size_t c = 0; c < path_terms_.size(); ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal) continue;
    t.term->calc(z.segment(stateIndex(N_), nx_), zero_u_, *constraint_data_[c]);
    g.segment(t.row, t.term->ng()) = constraint_data_[c]->g;
  }
}

void MultipleShootingNlp::doJacobianValues(const VectorCRef& z, VectorRef v) {
  if (!sensitivities_valid_) integrateSensitivities(z);
  int pos = 0;
  auto put = [&](const MatrixCRef& block, double sign) {
    for (Eigen::Index j = 0; j < block.cols(); ++j) {
      for (Eigen::Index i = 0; i < block.rows(); ++i) v[pos++] = sign * block(i, j);
    }
  };
  for (int k = 0; k < N_; ++k) {
    for (std::size_t c = 0; c < path_terms_.size(); ++c) {
      const PathTerm& t = path_terms_[c];
      if (t.terminal) continue;
      ConstraintData& d = *constraint_data_[c];
      t.term->calcDiff(z.segment(stateIndex(k), nx_), z.segment(inputIndex(k), nu_), d);
      put(d.gx, 1.0);
      if (t.term->dependsOnInput()) put(d.gu, 1.0);
    }
    put(S_x_.middleCols(k * nx_, nx_), -1.0);
    put(S_p_.middleCols(k * np_, nu_), -1.0);
    for (int i = 0; i < nx_; ++i) v[pos++] = 1.0;
    if (settings_.free_final_time) put(S_p_.col(k * np_ + nu_), -1.0);
  }
  for (std::size_t c = 0; c < path_terms_.size(); ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal) continue;
    ConstraintData& d = *constraint_data_[c];
    t.term->calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, d);
    put(d.gx, 1.0);
  }
}

void MultipleShootingNlp::intervalAdjoint(const VectorCRef& w, const VectorCRef& mu, VectorRef G) {
  x_work_ = w.head(nx_);
  p_work_ = w.tail(np_);
  flowWithSensitivities(x_work_, p_work_, S_x_work_, S_p_work_);
  G.head(nx_).noalias() = S_x_work_.transpose() * mu;
  G.tail(np_).noalias() = S_p_work_.transpose() * mu;
}

void MultipleShootingNlp::termAdjoint(std::size_t c, const VectorCRef& w, const VectorCRef& mu,
                                      VectorRef G) {
  ConstraintData& d = *constraint_data_[c];
  path_terms_[c].term->calcDiff(w.head(nx_), w.tail(nu_), d);
  G.head(nx_).noalias() = d.gx.transpose() * mu;
  G.tail(nu_).noalias() = d.gu.transpose() * mu;
}

void MultipleShootingNlp::doHessianValues(const VectorCRef& z, double sigma,
                                          const VectorCRef& lambda, VectorRef v) {
  const auto t0 = Clock::now();
  const bool free = settings_.free_final_time;
  const bool curvature = settings_.constraint_curvature;
  // Gauss-Newton: no term of a constraint is differentiated, and the interval maps add nothing
  // (the T row included).
  const std::size_t curved_terms = curvature ? path_terms_.size() : 0;
  if (!curvature) H_block_.setZero();
  const int nw = nx_ + np_;
  double tt = 0.0;  // (T, T) entry, summed over intervals
  int pos = 0;
  // Central differences of w -> G(w), symmetrised: the Hessian of mu^T Phi (or mu^T g).
  auto differentiate = [&](auto&& adjoint, int size, const VectorCRef& w0, const VectorCRef& mu,
                           MatrixRef H) {
    for (int j = 0; j < size; ++j) {
      const double h = settings_.hessian_step * std::max(1.0, std::abs(w0[j]));
      w_work_.head(size) = w0;
      w_work_[j] = w0[j] + h;
      adjoint(w_work_.head(size), mu, G_plus_.head(size));
      w_work_[j] = w0[j] - h;
      adjoint(w_work_.head(size), mu, G_minus_.head(size));
      H.col(j) = (G_plus_.head(size) - G_minus_.head(size)) / (2.0 * h);
    }
    for (int j = 0; j < size; ++j) {
      for (int i = j + 1; i < size; ++i) H(i, j) = H(j, i) = 0.5 * (H(i, j) + H(j, i));
    }
  };
  Vector& w0 = w0_work_;
  Matrix& B = H_node_;
  for (int k = 0; k < N_; ++k) {
    const int v0 = stateIndex(k);
    // Costs, exact.
    ocp_->stageCost().calcDiff(z.segment(v0, nx_), z.segment(inputIndex(k), nu_),
                               x_ref_.col(k), u_ref_.col(k), *stage_data_);
    B.setZero();
    B.topLeftCorner(nx_, nx_) = sigma * stage_data_->lxx;
    B.bottomRightCorner(nu_, nu_) = sigma * stage_data_->luu;
    B.bottomLeftCorner(nu_, nx_) = sigma * stage_data_->lux;
    B.topRightCorner(nx_, nu_) = sigma * stage_data_->lux.transpose();
    // Nonlinear path constraints.
    for (std::size_t c = 0; c < curved_terms; ++c) {
      const PathTerm& t = path_terms_[c];
      if (t.terminal || t.term->kind() != ConstraintKind::Nonlinear) continue;
      const VectorCRef mu = lambda.segment(k * node_rows_ + t.row, t.term->ng());
      differentiate([&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { termAdjoint(c, w, m, G); },
                    node_vars_, z.segment(v0, node_vars_), mu, H_term_);
      B += H_term_;
    }
    // Continuity: g = x_{k+1} - Phi(w), so the multipliers enter with a minus sign.
    if (curvature) {
      w0.head(node_vars_) = z.segment(v0, node_vars_);
      if (free) w0[nw - 1] = z[finalTimeIndex()];
      mu_work_ = -lambda.segment(k * node_rows_ + path_rows_, nx_);
      differentiate([&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { intervalAdjoint(w, m, G); },
                    nw, w0, mu_work_, H_block_);
      B += H_block_.topLeftCorner(node_vars_, node_vars_);
    }
    for (int j = 0; j < node_vars_; ++j) {
      for (int i = j; i < node_vars_; ++i) v[pos++] = B(i, j);
    }
    if (free) {
      for (int j = 0; j < node_vars_; ++j) v[pos++] = H_block_(nw - 1, j);
      tt += H_block_(nw - 1, nw - 1);
    }
  }
  ocp_->terminalCost().calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_),
                                zero_u_, *terminal_data_);
  Matrix& BN = H_final_;
  BN = sigma * terminal_data_->lxx;
  for (std::size_t c = 0; c < curved_terms; ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal || t.term->kind() != ConstraintKind::Nonlinear) continue;
    const VectorCRef mu = lambda.segment(t.row, t.term->ng());
    w0.head(nx_) = z.segment(stateIndex(N_), nx_);
    w0.segment(nx_, nu_).setZero();
    differentiate([&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { termAdjoint(c, w, m, G); },
                  node_vars_, w0.head(node_vars_), mu, H_term_);
    BN += H_term_.topLeftCorner(nx_, nx_);
  }
  for (int j = 0; j < nx_; ++j) {
    for (int i = j; i < nx_; ++i) v[pos++] = BN(i, j);
  }
  if (free) v[pos++] = tt;
  addIntegrationTime(secondsSince(t0), true);
}

std::string MultipleShootingNlp::doVariableName(int i) const {
  if (settings_.free_final_time && i == finalTimeIndex()) return "T (final time)";
  const int k = i / node_vars_;
  const int j = i % node_vars_;
  const auto& model = ocp_->dynamics();
  if (j < nx_) return "x_" + std::to_string(k) + "[" + model.stateNames()[j] + "]";
  return "u_" + std::to_string(k) + "[" + model.inputNames()[j - nx_] + "]";
}

std::string MultipleShootingNlp::doConstraintName(int i) const {
  if (i < N_ * node_rows_) {
    const int k = i / node_rows_;
    const int r = i % node_rows_;
    if (r >= path_rows_) {
      return "continuity " + std::to_string(k) + "->" + std::to_string(k + 1) + " [" +
             ocp_->dynamics().stateNames()[r - path_rows_] + "]";
    }
    for (const PathTerm& t : path_terms_) {
      if (!t.terminal && r >= t.row && r < t.row + t.term->ng()) {
        return t.term->rowName(r - t.row) + " at node " + std::to_string(k);
      }
    }
  }
  for (const PathTerm& t : path_terms_) {
    if (t.terminal && i >= t.row && i < t.row + t.term->ng()) {
      return t.term->rowName(i - t.row) + " at the final node";
    }
  }
  return NlpProblem::doConstraintName(i);
}

void MultipleShootingMpcSettings::validate() const {
  shooting.validate();
  if (shooting.free_final_time) {
    throw Error("MultipleShootingMpcSettings.shooting.free_final_time: expected false (MPC runs "
                "over a fixed horizon)");
  }
}

MultipleShootingController::MultipleShootingController(std::string name,
                                                       const OptimalControlProblem& ocp,
                                                       std::unique_ptr<NlpSolver> solver,
                                                       const MultipleShootingMpcSettings& settings,
                                                       IntegratorFactory integrator,
                                                       std::unique_ptr<NlpSolver> warm_solver)
    : Controller(std::move(name), ocp.nx(), ocp.nu()),
      ocp_(&ocp),
      settings_(settings),
      cold_(std::move(solver)),
      warm_(std::move(warm_solver)) {
  if (!cold_) {
    throw Error("MultipleShootingController '" + this->name() +
                "': solver is null (expected an NlpSolver, e.g. IpoptSolver or NloptSolver)");
  }
  settings_.validate();
  nlp_ = std::make_unique<MultipleShootingNlp>(ocp, settings_.shooting, std::move(integrator));
  x_ref_ = Matrix::Zero(ocp.nx(), ocp.horizon() + 1);
  u_ref_ = Matrix::Zero(ocp.nu(), ocp.horizon());
  u_unused_ = Vector::Zero(ocp.nu());
}

MultipleShootingController::~MultipleShootingController() = default;

void MultipleShootingController::doReset(double, const VectorCRef& x0) {
  have_previous_ = false;
  nlp_->setInitialState(x0);
}

void MultipleShootingController::doComputeInput(double t, const VectorCRef& x,
                                                const ReferenceTrajectory& reference, VectorRef u,
                                                ControllerStats& stats) {
  if (reference.nx() != nx() || reference.nu() != nu()) {
    throw Error("controller '" + name() + "': reference of size (" + std::to_string(reference.nx()) +
                ", " + std::to_string(reference.nu()) + "), expected (" + std::to_string(nx()) +
                ", " + std::to_string(nu()) + ")");
  }
  const double dt = ocp_->dt();
  const int N = ocp_->horizon();
  for (int k = 0; k <= N; ++k) {
    reference.evaluate(t + k * dt, x_ref_.col(k),
                       k < N ? VectorRef(u_ref_.col(k)) : VectorRef(u_unused_));
  }
  nlp_->setReferences(x_ref_, u_ref_);

  const bool warm = settings_.warm_start && have_previous_;
  if (warm) {
    nlp_->shift(result_);
  } else {
    // Cold start: every node at the measured state, inputs at their reference.
    Matrix X = x.replicate(1, N + 1);
    nlp_->setInitialTrajectory(X, u_ref_);
  }
  nlp_->setInitialState(x);
  NlpSolver& solver = warm && warm_ ? *warm_ : *cold_;
  solver.solve(*nlp_, result_);
  have_previous_ = result_.status == SolveStatus::Success || result_.status == SolveStatus::MaxIterations;
  u = result_.x.segment(nlp_->inputIndex(0), nu());
  stats.status = result_.status;
  stats.iterations = result_.iterations;
  stats.residual = result_.constraint_violation;
  stats.timing.integrator = result_.timing.integration;
  stats.timing.model = std::max(0.0, result_.timing.function_evaluations -
                                         result_.evaluations.value_integration_time);
  stats.timing.derivatives = std::max(0.0, result_.timing.derivatives -
                                               result_.evaluations.sensitivity_integration_time);
  stats.timing.solver = result_.timing.solver;
}

}  // namespace octane::formulations
