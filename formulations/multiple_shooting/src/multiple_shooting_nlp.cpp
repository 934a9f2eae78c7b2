#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"
#include "shooting_detail.hpp"

namespace octane::formulations {

using namespace shooting_detail;

/// x' = s f(x, u, p_model) with integrator parameters (u, [T]): s = T under time scaling, 1
/// otherwise. The model's own parameters are the OCP's and are held fixed.
///
/// With Lagrange terms or integral constraints the state carries quadratures after the model's
/// nx states: q' = s L(x, u) (the weighted sum of the Lagrange terms, one entry) and
/// q' = s h(x, u) (each integral constraint's rows). They start at zero on every interval, so the
/// end value is the interval's integral, computed by the same integrator as the states (RK4:
/// along its stages, fourth order).
class MultipleShootingNlp::ShootingOde final : public OdeSystem {
 public:
  /// linear: inputs interpolated linearly over the interval [0, h] between the integrator
  /// parameters u_k and u_{k+1} (piecewise-linear inputs); otherwise u_k is held.
  ShootingOde(const OptimalControlProblem& ocp, bool free_time, bool linear, double h)
      : model_(ocp.dynamics()),
        params_(ocp.parameters()),
        nx_(model_.nx()),
        nu_(model_.nu()),
        free_time_(free_time),
        linear_(linear),
        h_(h),
        nuw_(linear ? 2 * nu_ : nu_),
        ws_(model_.makeWorkspace()) {
    for (const FreeParameter& f : ocp.freeParameters()) free_index_.push_back(f.index);
    npf_ = static_cast<int>(free_index_.size());
    pw_ = params_;
    if (ocp.lagrangeCost().size() > 0) {
      lagrange_ = &ocp.lagrangeCost();
      lagrange_data_ = lagrange_->makeWorkspace();
      nq_ = 1;
    }
    for (const auto& c : ocp.integralConstraints()) {
      integrals_.push_back(c.get());
      integral_data_.push_back(c->makeWorkspace());
      nq_ += c->ng();
    }
    zero_x_ = Vector::Zero(nx_);
    zero_u_ = Vector::Zero(nu_);
    u_work_ = Vector::Zero(nu_);
  }

  int nx() const override { return nx_ + nq_; }
  int np() const override { return nuw_ + (free_time_ ? 1 : 0) + npf_; }
  bool hasJacobians() const override { return true; }
  int quadratures() const { return nq_; }

  void rhs(double t, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    if (linear_) {
      generalRhs(t, x, p, xdot);
      return;
    }
    if (nq_ == 0) {
      model_.calc(x, p.head(nu_), modelParameters(p), *ws_);
      xdot = scale(p) * ws_->f;
      return;
    }
    const double s = scale(p);
    model_.calc(x.head(nx_), p.head(nu_), modelParameters(p), *ws_);
    xdot.head(nx_) = s * ws_->f;
    int row = nx_;
    if (lagrange_) {
      lagrange_->calc(x.head(nx_), p.head(nu_), zero_x_, zero_u_, *lagrange_data_);
      xdot[row++] = s * lagrange_data_->value;
    }
    for (std::size_t c = 0; c < integrals_.size(); ++c) {
      integrals_[c]->calc(x.head(nx_), p.head(nu_), *integral_data_[c]);
      xdot.segment(row, integrals_[c]->ng()) = s * integral_data_[c]->g;
      row += integrals_[c]->ng();
    }
  }

  void jacobians(double t, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    if (linear_) {
      generalJacobians(t, x, p, J_x, J_p);
      return;
    }
    if (nq_ == 0) {
      model_.calcDiff(x, p.head(nu_), modelParameters(p), *ws_);
      const double s = scale(p);
      J_x = s * ws_->fx;
      J_p.leftCols(nu_) = s * ws_->fu;
      if (free_time_) J_p.col(nu_) = ws_->f;
      for (int i = 0; i < npf_; ++i) J_p.col(parameterColumn(i)) = s * ws_->fp.col(free_index_[i]);
      return;
    }
    const double s = scale(p);
    model_.calcDiff(x.head(nx_), p.head(nu_), modelParameters(p), *ws_);
    J_x.setZero();  // the quadratures never feed back: their columns stay zero
    J_x.topLeftCorner(nx_, nx_) = s * ws_->fx;
    J_p.topLeftCorner(nx_, nu_) = s * ws_->fu;
    if (free_time_) J_p.col(nu_).head(nx_) = ws_->f;
    for (int i = 0; i < npf_; ++i) {
      // The quadratures do not read the model's parameters.
      J_p.col(parameterColumn(i)).head(nx_) = s * ws_->fp.col(free_index_[i]);
      J_p.col(parameterColumn(i)).tail(nq_).setZero();
    }
    int row = nx_;
    if (lagrange_) {
      lagrange_->calcGradient(x.head(nx_), p.head(nu_), zero_x_, zero_u_, *lagrange_data_);
      J_x.row(row).head(nx_) = s * lagrange_data_->lx.transpose();
      J_p.row(row).head(nu_) = s * lagrange_data_->lu.transpose();
      if (free_time_) J_p(row, nu_) = lagrange_data_->value;
      ++row;
    }
    for (std::size_t c = 0; c < integrals_.size(); ++c) {
      ConstraintData& d = *integral_data_[c];
      const int ng = integrals_[c]->ng();
      integrals_[c]->calcDiff(x.head(nx_), p.head(nu_), d);
      J_x.block(row, 0, ng, nx_) = s * d.gx;
      J_p.block(row, 0, ng, nu_) = s * d.gu;
      if (free_time_) J_p.col(nu_).segment(row, ng) = d.g;
      row += ng;
    }
  }

 private:
  double scale(const VectorCRef& p) const { return free_time_ ? p[nuw_] : 1.0; }
  int parameterColumn(int i) const { return nuw_ + (free_time_ ? 1 : 0) + i; }

  /// Weight of u_{k+1} at time t of the interval (piecewise-linear inputs).
  double weight(double t) const { return std::clamp(t / h_, 0.0, 1.0); }
  /// u(t) = (1 - a) u_k + a u_{k+1} into u_work_.
  void inputAt(double t, const VectorCRef& p) {
    const double a = weight(t);
    u_work_ = (1.0 - a) * p.head(nu_) + a * p.segment(nu_, nu_);
  }

  // Piecewise-linear inputs, with or without quadratures.
  void generalRhs(double t, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) {
    inputAt(t, p);
    const double s = scale(p);
    model_.calc(x.head(nx_), u_work_, modelParameters(p), *ws_);
    xdot.head(nx_) = s * ws_->f;
    int row = nx_;
    if (lagrange_) {
      lagrange_->calc(x.head(nx_), u_work_, zero_x_, zero_u_, *lagrange_data_);
      xdot[row++] = s * lagrange_data_->value;
    }
    for (std::size_t c = 0; c < integrals_.size(); ++c) {
      integrals_[c]->calc(x.head(nx_), u_work_, *integral_data_[c]);
      xdot.segment(row, integrals_[c]->ng()) = s * integral_data_[c]->g;
      row += integrals_[c]->ng();
    }
  }

  void generalJacobians(double t, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                        MatrixRef J_p) {
    inputAt(t, p);
    const double a = weight(t);
    const double s = scale(p);
    const int tc = nuw_;  // column of T
    model_.calcDiff(x.head(nx_), u_work_, modelParameters(p), *ws_);
    J_x.setZero();
    J_p.setZero();
    J_x.topLeftCorner(nx_, nx_) = s * ws_->fx;
    J_p.block(0, 0, nx_, nu_) = ((1.0 - a) * s) * ws_->fu;
    J_p.block(0, nu_, nx_, nu_) = (a * s) * ws_->fu;
    if (free_time_) J_p.col(tc).head(nx_) = ws_->f;
    for (int i = 0; i < npf_; ++i) {
      J_p.col(parameterColumn(i)).head(nx_) = s * ws_->fp.col(free_index_[i]);
    }
    int row = nx_;
    if (lagrange_) {
      lagrange_->calcGradient(x.head(nx_), u_work_, zero_x_, zero_u_, *lagrange_data_);
      J_x.row(row).head(nx_) = s * lagrange_data_->lx.transpose();
      J_p.row(row).head(nu_) = ((1.0 - a) * s) * lagrange_data_->lu.transpose();
      J_p.row(row).segment(nu_, nu_) = (a * s) * lagrange_data_->lu.transpose();
      if (free_time_) J_p(row, tc) = lagrange_data_->value;
      ++row;
    }
    for (std::size_t c = 0; c < integrals_.size(); ++c) {
      ConstraintData& d = *integral_data_[c];
      const int ng = integrals_[c]->ng();
      integrals_[c]->calcDiff(x.head(nx_), u_work_, d);
      J_x.block(row, 0, ng, nx_) = s * d.gx;
      J_p.block(row, 0, ng, nu_) = ((1.0 - a) * s) * d.gu;
      J_p.block(row, nu_, ng, nu_) = (a * s) * d.gu;
      if (free_time_) J_p.col(tc).segment(row, ng) = d.g;
      row += ng;
    }
  }
  /// The OCP's parameters with the free ones taken from the integrator parameters.
  const Vector& modelParameters(const VectorCRef& p) {
    if (npf_ == 0) return params_;
    pw_ = params_;
    for (int i = 0; i < npf_; ++i) pw_[free_index_[i]] = p[parameterColumn(i)];
    return pw_;
  }

  const ContinuousDynamics& model_;
  const Vector& params_;
  std::vector<int> free_index_;
  int npf_ = 0;
  Vector pw_;
  int nx_;
  int nu_;
  bool free_time_;
  bool linear_;
  double h_;
  int nuw_;  // input entries among the integrator parameters: u_k [, u_{k+1}]
  std::unique_ptr<DynamicsData> ws_;
  Vector u_work_;
  int nq_ = 0;
  const CostSum* lagrange_ = nullptr;
  std::unique_ptr<CostData> lagrange_data_;
  std::vector<const ConstraintTerm*> integrals_;
  std::vector<std::unique_ptr<ConstraintData>> integral_data_;
  Vector zero_x_;
  Vector zero_u_;
};

void MultipleShootingSettings::validate() const {
  if (!(final_time_weight >= 0.0) || !std::isfinite(final_time_weight)) {
    throw Error("MultipleShootingSettings.final_time_weight: expected a finite number >= 0, got " +
                formatNumber(final_time_weight));
  }
  requirePositive("MultipleShootingSettings.min_final_time", min_final_time);
  requirePositive("MultipleShootingSettings.max_final_time", max_final_time);
  if (min_final_time > max_final_time) {
    throw Error("MultipleShootingSettings: expected min_final_time <= max_final_time, got " +
                formatNumber(min_final_time) + " > " + formatNumber(max_final_time));
  }
  if (threads < 1) {
    throw Error("MultipleShootingSettings.threads: expected an integer >= 1, got " +
                std::to_string(threads));
  }
  if (free_final_time &&
      !(initial_final_time >= min_final_time && initial_final_time <= max_final_time)) {
    throw Error("MultipleShootingSettings.initial_final_time: expected a value in [" +
                formatNumber(min_final_time) + ", " + formatNumber(max_final_time) + "], got " +
                formatNumber(initial_final_time));
  }
}

int MultipleShootingNlp::countVariables(const OptimalControlProblem& ocp,
                                        const MultipleShootingSettings& s) {
  s.validate();
  ocp.validate();
  if (s.free_final_time && ocp.hasFreeFinalTime()) {
    throw Error(
        "multiple shooting: the final time is free both in the problem (FreeFinalTime) "
        "and in MultipleShootingSettings.free_final_time; keep the problem's and set "
        "free_final_time = false");
  }
  const bool free = s.free_final_time || ocp.hasFreeFinalTime();
  const bool linear = s.inputs == InputInterpolation::PiecewiseLinear;
  return ocp.horizon() * (ocp.nx() + ocp.nu()) + ocp.nx() + (linear ? ocp.nu() : 0) +
         (free ? 1 : 0) + static_cast<int>(ocp.freeParameters().size());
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
  int integral = 0;
  for (const auto& c : ocp.integralConstraints()) integral += c->ng();
  return ocp.horizon() * (path + ocp.nx()) + terminal + integral;
}

MultipleShootingNlp::MultipleShootingNlp(const OptimalControlProblem& ocp,
                                         const MultipleShootingSettings& settings,
                                         IntegratorFactory integrator)
    : NlpProblem("multiple shooting (" + ocp.dynamics().name() + ")", countVariables(ocp, settings),
                 countConstraints(ocp)),
      ocp_(&ocp),
      settings_(settings),
      N_(ocp.horizon()),
      nx_(ocp.nx()),
      nu_(ocp.nu()),
      free_(settings.free_final_time || ocp.hasFreeFinalTime()),
      npf_(static_cast<int>(ocp.freeParameters().size())),
      linear_(settings.inputs == InputInterpolation::PiecewiseLinear),
      nuw_(linear_ ? 2 * ocp.nu() : ocp.nu()),
      np_(nuw_ + (free_ ? 1 : 0) + npf_),
      node_vars_(ocp.nx() + ocp.nu()) {
  if (ocp.hasFreeFinalTime()) {
    t_min_ = ocp.freeFinalTime().lower;
    t_max_ = ocp.freeFinalTime().upper;
    t_guess_ = ocp.freeFinalTime().initialGuess();
    t_weight_ = 0.0;
  } else {
    t_min_ = settings.min_final_time;
    t_max_ = settings.max_final_time;
    t_guess_ = settings.initial_final_time;
    t_weight_ = settings.final_time_weight;
  }
  has_lagrange_ = ocp.lagrangeCost().size() > 0;
  has_mayer_ = ocp.mayerCost().size() > 0;
  path_rows_ = 0;
  int jac = 0;
  for (const auto& c : ocp.stageConstraints()) {
    if (isBoundTerm(*c)) continue;
    path_terms_.push_back({c.get(), false, path_rows_, jac});
    path_rows_ += c->ng();
    jac += c->ng() * (nx_ + (c->dependsOnInput() ? nu_ : 0));
  }
  node_rows_ = path_rows_ + nx_;
  jac_node_ = jac + nx_ * nx_ + nx_ * nu_ + nx_ + (linear_ ? nx_ * nu_ : 0) + (free_ ? nx_ : 0) +
              npf_ * nx_;
  int row = N_ * node_rows_;
  jac = N_ * jac_node_;
  for (const auto& c : ocp.terminalConstraints()) {
    if (isBoundTerm(*c)) continue;
    path_terms_.push_back({c.get(), true, row, jac});
    row += c->ng();
    jac += c->ng() * nx_;
  }
  for (const PathTerm& t : path_terms_) constraint_data_.push_back(t.term->makeWorkspace());
  integral_row0_ = row;
  integral_rows_ = 0;
  for (const auto& c : ocp.integralConstraints()) {
    integral_terms_.push_back(c.get());
    integral_rows_ += c->ng();
  }

  ode_ = std::make_unique<ShootingOde>(ocp, free_, linear_, intervalEnd());
  nq_ = ode_->quadratures();
  nxa_ = nx_ + nq_;
  if (!integrator) integrator = rk4Integrator();
  integrator_ = integrator(*ode_);
  if (!integrator_) throw Error("multiple shooting: the integrator factory returned no integrator");
  if (integrator_->nx() != nxa_ || integrator_->np() != np_) {
    throw Error("multiple shooting: integrator '" + std::string(integrator_->name()) +
                "' was made for (nx, np) = (" + std::to_string(integrator_->nx()) + ", " +
                std::to_string(integrator_->np()) + "), expected (" + std::to_string(nxa_) + ", " +
                std::to_string(np_) + ")");
  }
  if (!integrator_->supportsSensitivities()) {
    throw Error("multiple shooting: integrator '" + std::string(integrator_->name()) +
                "' does not support forward sensitivities (the continuity Jacobian needs them)");
  }
  // More threads than intervals would idle.
  const int threads = std::min(settings.threads, N_);
  for (int l = 1; l < threads; ++l) {
    Lane lane;
    lane.ode = std::make_unique<ShootingOde>(ocp, free_, linear_, intervalEnd());
    lane.integrator = integrator(*lane.ode);
    if (!lane.integrator) {
      throw Error("multiple shooting: the integrator factory returned no integrator");
    }
    lane.x = Vector::Zero(nxa_);
    lane.p = Vector::Zero(np_);
    lanes_.push_back(std::move(lane));
  }
  lane_errors_.assign(static_cast<std::size_t>(threads), nullptr);
  x_ref_ = Matrix::Zero(nx_, N_ + 1);
  u_ref_ = Matrix::Zero(nu_, N_);
  stage_data_ = ocp.stageCost().makeWorkspace();
  terminal_data_ = ocp.terminalCost().makeWorkspace();
  mayer_data_ = ocp.mayerCost().makeWorkspace();
  mayer_w_ = Vector::Zero(nx_ + 1);
  mayer_ref_ = Vector::Zero(nx_ + 1);
  zero_u_ = Vector::Zero(nu_);
  zero_none_ = Vector::Zero(0);
  x_work_ = Vector::Zero(nxa_);
  p_work_ = Vector::Zero(np_);
  phi_ = Matrix::Zero(nxa_, N_);
  S_x_ = Matrix::Zero(nxa_, nxa_ * N_);
  S_p_ = Matrix::Zero(nxa_, np_ * N_);
  S_x_work_ = Matrix::Zero(nxa_, nxa_);
  S_p_work_ = Matrix::Zero(nxa_, np_);
  w_work_ = Vector::Zero(nx_ + np_);
  G_plus_ = Vector::Zero(nx_ + np_);
  G_minus_ = Vector::Zero(nx_ + np_);
  H_block_ = Matrix::Zero(nx_ + np_, nx_ + np_);
  H_term_ = Matrix::Zero(nx_ + nu_, nx_ + nu_);
  H_node_ = Matrix::Zero(nx_ + nu_, nx_ + nu_);
  H_final_ = Matrix::Zero(nx_, nx_);
  w0_work_ = Vector::Zero(nx_ + np_);
  mu_work_ = Vector::Zero(nxa_);
  H_globals_ = Matrix::Zero(np_ - nuw_, np_ - nuw_);
  carry_uu_ = Matrix::Zero(nu_, nu_);
  carry_globals_ = Matrix::Zero(np_ - nuw_, nu_);
  buildBoundsAndPattern();
}

MultipleShootingNlp::~MultipleShootingNlp() = default;

int MultipleShootingNlp::stateIndex(int k) const {
  if (k < 0 || k > N_)
    throw Error("multiple shooting: state node " + std::to_string(k) + " outside [0, N]");
  return k * node_vars_;
}

int MultipleShootingNlp::inputIndex(int k) const {
  if (k < 0 || k >= inputColumns()) {
    throw Error("multiple shooting: input node " + std::to_string(k) +
                (linear_ ? " outside [0, N]" : " outside [0, N)"));
  }
  return k * node_vars_ + nx_;
}

int MultipleShootingNlp::parameterIndex(int i) const {
  if (i < 0 || i >= npf_) {
    throw Error("multiple shooting: free parameter " + std::to_string(i) + " outside [0, " +
                std::to_string(npf_) + ")");
  }
  return globalsIndex() + (free_ ? 1 : 0) + i;
}

int MultipleShootingNlp::globalsIndex() const {
  return N_ * node_vars_ + nx_ + (linear_ ? nu_ : 0);
}

int MultipleShootingNlp::inputColumns() const { return N_ + (linear_ ? 1 : 0); }

int MultipleShootingNlp::parameterColumn(int i) const { return nuw_ + (free_ ? 1 : 0) + i; }

void MultipleShootingNlp::setParameterGuess(const VectorCRef& p) {
  requireSize("multiple shooting: free parameter guess", p.size(), npf_);
  requireFinite("multiple shooting: free parameter guess", p);
  Vector guess = initialGuess();
  for (int i = 0; i < npf_; ++i) {
    const auto& f = ocp_->freeParameters()[static_cast<std::size_t>(i)];
    if (!(p[i] >= f.lower && p[i] <= f.upper)) {
      throw Error("multiple shooting: guess of free parameter p[" + std::to_string(f.index) +
                  "] = " + formatNumber(p[i]) + " outside its bounds");
    }
    guess[parameterIndex(i)] = p[i];
  }
  setInitialGuess(guess);
}

Vector MultipleShootingNlp::freeParameters(const VectorCRef& z) const {
  requireSize("multiple shooting: z", z.size(), n());
  Vector p(npf_);
  for (int i = 0; i < npf_; ++i) p[i] = z[parameterIndex(i)];
  return p;
}

int MultipleShootingNlp::finalTimeIndex() const {
  if (!free_) throw Error("multiple shooting: the final time is not a variable");
  return globalsIndex();
}

double MultipleShootingNlp::intervalEnd() const { return free_ ? 1.0 / N_ : ocp_->dt(); }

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
  if (!(linear_ && U.cols() == N_ + 1)) {
    requireShape("multiple shooting: initial input trajectory U", U, nu_, N_);
  }
  requireFinite("multiple shooting: initial state trajectory X", X);
  requireFinite("multiple shooting: initial input trajectory U", U);
  Vector guess(n());
  for (int k = 0; k < N_; ++k) {
    guess.segment(stateIndex(k), nx_) = X.col(k);
    guess.segment(inputIndex(k), nu_) = U.col(k);
  }
  guess.segment(stateIndex(N_), nx_) = X.col(N_);
  if (linear_) guess.segment(inputIndex(N_), nu_) = U.col(U.cols() == N_ + 1 ? N_ : N_ - 1);
  for (int i = 0; i < npf_; ++i) guess[parameterIndex(i)] = initialGuess()[parameterIndex(i)];
  if (free_) {
    if (!(T >= t_min_ && T <= t_max_)) {
      throw Error("multiple shooting: initial final time T = " + formatNumber(T) +
                  " outside the bounds [" + formatNumber(t_min_) + ", " + formatNumber(t_max_) +
                  "]");
    }
    guess[finalTimeIndex()] = T;
  }
  setInitialGuess(guess);
}

void MultipleShootingNlp::setInitialGuessBySimulation(const MatrixCRef& U, double T) {
  if (!(linear_ && U.cols() == N_ + 1)) {
    requireShape("multiple shooting: initial input trajectory U", U, nu_, N_);
  }
  requireFinite("multiple shooting: initial input trajectory U", U);
  Matrix X(nx_, N_ + 1);
  X.col(0) = initialGuess().head(nx_);
  for (int k = 0; k < N_; ++k) {
    x_work_.head(nx_) = X.col(k);
    x_work_.tail(nq_).setZero();
    p_work_.head(nu_) = U.col(k);
    if (linear_)
      p_work_.segment(nu_, nu_) = U.col(std::min<int>(k + 1, static_cast<int>(U.cols()) - 1));
    if (free_) p_work_[nuw_] = T;
    for (int i = 0; i < npf_; ++i) p_work_[parameterColumn(i)] = initialGuess()[parameterIndex(i)];
    flow(x_work_, p_work_);
    X.col(k + 1) = x_work_.head(nx_);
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
  Matrix U(nu_, inputColumns());
  for (int k = 0; k < inputColumns(); ++k) U.col(k) = z.segment(inputIndex(k), nu_);
  return U;
}

double MultipleShootingNlp::finalTime(const VectorCRef& z) const {
  requireSize("multiple shooting: z", z.size(), n());
  return free_ ? z[finalTimeIndex()] : N_ * ocp_->dt();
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

void MultipleShootingNlp::integrateIntervals(const VectorCRef& z, int lane, int begin, int end,
                                             bool sensitivities) {
  Integrator& integrator = lane == 0 ? *integrator_ : *lanes_[lane - 1].integrator;
  Vector& x = lane == 0 ? x_work_ : lanes_[lane - 1].x;
  Vector& p = lane == 0 ? p_work_ : lanes_[lane - 1].p;
  const double t1 = intervalEnd();
  for (int k = begin; k < end; ++k) {
    x.head(nx_) = z.segment(stateIndex(k), nx_);
    x.tail(nq_).setZero();
    p.head(nu_) = z.segment(inputIndex(k), nu_);
    if (linear_) p.segment(nu_, nu_) = z.segment(inputIndex(k + 1), nu_);
    if (free_) p[nuw_] = z[finalTimeIndex()];
    for (int i = 0; i < npf_; ++i) p[parameterColumn(i)] = z[parameterIndex(i)];
    if (sensitivities) {
      integrator.integrateWithSensitivities(0.0, t1, x, p, S_x_.middleCols(k * nxa_, nxa_),
                                            S_p_.middleCols(k * np_, np_));
    } else {
      integrator.integrate(0.0, t1, x, p);
    }
    phi_.col(k) = x;
  }
}

void MultipleShootingNlp::integrateAll(const VectorCRef& z, bool sensitivities) {
  const int threads = static_cast<int>(lanes_.size()) + 1;
  if (threads == 1) {
    integrateIntervals(z, 0, 0, N_, sensitivities);
    return;
  }
  // Thread l takes intervals [l N / threads, (l + 1) N / threads): a fixed assignment, so every
  // interval is integrated by the same integrator on every call. An exception (an integrator
  // failure) is carried out of the parallel region and the one of the earliest interval is
  // rethrown, as the sequential loop would.
  std::vector<std::exception_ptr>& errors = lane_errors_;
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int l = 0; l < threads; ++l) {
    errors[static_cast<std::size_t>(l)] = nullptr;
    try {
      integrateIntervals(z, l, l * N_ / threads, (l + 1) * N_ / threads, sensitivities);
    } catch (...) {
      errors[static_cast<std::size_t>(l)] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void MultipleShootingNlp::integrateValues(const VectorCRef& z) {
  const auto t0 = Clock::now();
  integrateAll(z, false);
  values_valid_ = true;
  addIntegrationTime(secondsSince(t0), false);
}

void MultipleShootingNlp::integrateSensitivities(const VectorCRef& z) {
  const auto t0 = Clock::now();
  integrateAll(z, true);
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
  ocp_->terminalCost().calc(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_), zero_u_,
                            *terminal_data_);
  f += terminal_data_->value;
  if (settings_.free_final_time) f += settings_.final_time_weight * z[finalTimeIndex()];
  if (has_lagrange_) {
    if (!values_valid_) integrateValues(z);
    for (int k = 0; k < N_; ++k) f += phi_(nx_, k);
  }
  if (has_mayer_) {
    mayerPoint(z);
    ocp_->mayerCost().calc(mayer_w_, zero_none_, mayer_ref_, zero_none_, *mayer_data_);
    f += mayer_data_->value;
  }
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
  ocp_->terminalCost().calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_), zero_u_,
                                *terminal_data_);
  grad.segment(stateIndex(N_), nx_) = terminal_data_->lx;
  if (free_) grad[finalTimeIndex()] = t_weight_;
  if (has_lagrange_) {
    if (!sensitivities_valid_) integrateSensitivities(z);
    for (int k = 0; k < N_; ++k) {
      grad.segment(stateIndex(k), nx_) += S_x_.block(nx_, k * nxa_, 1, nx_).transpose();
      grad.segment(inputIndex(k), nu_) += S_p_.block(nx_, k * np_, 1, nu_).transpose();
      if (linear_)
        grad.segment(inputIndex(k + 1), nu_) += S_p_.block(nx_, k * np_ + nu_, 1, nu_).transpose();
      if (free_) grad[finalTimeIndex()] += S_p_(nx_, k * np_ + nuw_);
      for (int i = 0; i < npf_; ++i)
        grad[parameterIndex(i)] += S_p_(nx_, k * np_ + parameterColumn(i));
    }
  }
  if (has_mayer_) {
    mayerPoint(z);
    ocp_->mayerCost().calcGradient(mayer_w_, zero_none_, mayer_ref_, zero_none_, *mayer_data_);
    grad.segment(stateIndex(N_), nx_) += mayer_data_->lx.head(nx_);
    if (free_) grad[finalTimeIndex()] += mayer_data_->lx[nx_];
  }
}

void MultipleShootingNlp::mayerPoint(const VectorCRef& z) {
  mayer_w_.head(nx_) = z.segment(stateIndex(N_), nx_);
  mayer_w_[nx_] = finalTime(z);
}

int MultipleShootingNlp::integralStateRow() const { return nx_ + (has_lagrange_ ? 1 : 0); }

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
    g.segment(r0 + path_rows_, nx_) = z.segment(stateIndex(k + 1), nx_) - phi_.col(k).head(nx_);
  }
  for (std::size_t c = 0; c < path_terms_.size(); ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal) continue;
    t.term->calc(z.segment(stateIndex(N_), nx_), zero_u_, *constraint_data_[c]);
    g.segment(t.row, t.term->ng()) = constraint_data_[c]->g;
  }
  if (integral_rows_ > 0) {
    g.segment(integral_row0_, integral_rows_) =
        phi_.middleRows(integralStateRow(), integral_rows_).rowwise().sum();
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
    put(S_x_.block(0, k * nxa_, nx_, nx_), -1.0);
    put(S_p_.block(0, k * np_, nx_, nu_), -1.0);
    for (int i = 0; i < nx_; ++i) v[pos++] = 1.0;
    if (linear_) put(S_p_.block(0, k * np_ + nu_, nx_, nu_), -1.0);
    if (free_) put(S_p_.block(0, k * np_ + nuw_, nx_, 1), -1.0);
    for (int i = 0; i < npf_; ++i) put(S_p_.block(0, k * np_ + parameterColumn(i), nx_, 1), -1.0);
  }
  for (std::size_t c = 0; c < path_terms_.size(); ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal) continue;
    ConstraintData& d = *constraint_data_[c];
    t.term->calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, d);
    put(d.gx, 1.0);
  }
  const int q0 = integralStateRow();
  for (int r = 0; r < integral_rows_; ++r) {
    double dT = 0.0;
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < nx_; ++j) v[pos++] = S_x_(q0 + r, k * nxa_ + j);
      for (int j = 0; j < nu_; ++j) {
        // u_k starts interval k and, with piecewise-linear inputs, ends interval k - 1.
        double d = S_p_(q0 + r, k * np_ + j);
        if (linear_ && k > 0) d += S_p_(q0 + r, (k - 1) * np_ + nu_ + j);
        v[pos++] = d;
      }
      if (free_) dT += S_p_(q0 + r, k * np_ + nuw_);
    }
    if (linear_) {
      for (int j = 0; j < nu_; ++j) v[pos++] = S_p_(q0 + r, (N_ - 1) * np_ + nu_ + j);
    }
    if (free_) v[pos++] = dT;
    for (int i = 0; i < npf_; ++i) {
      double dp = 0.0;
      for (int k = 0; k < N_; ++k) dp += S_p_(q0 + r, k * np_ + parameterColumn(i));
      v[pos++] = dp;
    }
  }
}

std::string MultipleShootingNlp::doVariableName(int i) const {
  if (free_ && i == finalTimeIndex()) return "T (final time)";
  if (npf_ > 0 && i >= parameterIndex(0)) {
    return "p[" +
           std::to_string(
               ocp_->freeParameters()[static_cast<std::size_t>(i - parameterIndex(0))].index) +
           "] (free parameter)";
  }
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
  int r = integral_row0_;
  for (const ConstraintTerm* c : integral_terms_) {
    if (i >= r && i < r + c->ng()) return "integral of " + c->rowName(i - r);
    r += c->ng();
  }
  return NlpProblem::doConstraintName(i);
}

}  // namespace octane::formulations
