// The NLP's bounds and its Jacobian and Hessian sparsity patterns, declared once per transcription.
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "octane/core/error.hpp"
#include "shooting_detail.hpp"

namespace octane::formulations {

using namespace shooting_detail;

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
      for (int k = 0; k < inputColumns(); ++k) intersect(*c, inputIndex(k), k);
    }
  }
  for (const auto& c : ocp_->terminalConstraints()) {
    if (c->kind() == ConstraintKind::StateBounds) intersect(*c, stateIndex(N_), N_);
  }
  Vector guess = Vector::Zero(n());
  if (free_) {
    lower[finalTimeIndex()] = t_min_;
    upper[finalTimeIndex()] = t_max_;
    guess[finalTimeIndex()] = t_guess_;
  }
  for (int i = 0; i < npf_; ++i) {
    const FreeParameter& f = ocp_->freeParameters()[static_cast<std::size_t>(i)];
    lower[parameterIndex(i)] = f.lower;
    upper[parameterIndex(i)] = f.upper;
    guess[parameterIndex(i)] = f.guess;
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
  {
    int r = integral_row0_;
    for (const ConstraintTerm* c : integral_terms_) {
      g_lower.segment(r, c->ng()) = c->lower();
      g_upper.segment(r, c->ng()) = c->upper();
      r += c->ng();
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
    if (linear_) {
      for (int j = 0; j < nu_; ++j) {
        for (int i = 0; i < nx_; ++i) p.add(rc + i, inputIndex(k + 1) + j);
      }
    }
    if (free_) {
      for (int i = 0; i < nx_; ++i) p.add(rc + i, finalTimeIndex());
    }
    for (int q = 0; q < npf_; ++q) {
      for (int i = 0; i < nx_; ++i) p.add(rc + i, parameterIndex(q));
    }
  }
  for (const PathTerm& t : path_terms_) {
    if (!t.terminal) continue;
    for (int j = 0; j < nx_; ++j) {
      for (int i = 0; i < t.term->ng(); ++i) p.add(t.row + i, stateIndex(N_) + j);
    }
  }
  // Integral constraints: each row depends on every (x_k, u_k), k < N, and T.
  for (int r = 0; r < integral_rows_; ++r) {
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < node_vars_; ++j) p.add(integral_row0_ + r, stateIndex(k) + j);
    }
    if (linear_) {
      for (int j = 0; j < nu_; ++j) p.add(integral_row0_ + r, inputIndex(N_) + j);
    }
    if (free_) p.add(integral_row0_ + r, finalTimeIndex());
    for (int q = 0; q < npf_; ++q) p.add(integral_row0_ + r, parameterIndex(q));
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
      // Piecewise-linear inputs: interval k couples u_{k+1} with (x_k, u_k).
      if (linear_) {
        for (int j = 0; j < node_vars_; ++j) {
          for (int i = 0; i < nu_; ++i) h.add(inputIndex(k + 1) + i, v0 + j);
        }
      }
      if (free_) {
        for (int j = 0; j < node_vars_; ++j) h.add(finalTimeIndex(), v0 + j);
      }
      for (int q = 0; q < npf_; ++q) {
        for (int j = 0; j < node_vars_; ++j) h.add(parameterIndex(q), v0 + j);
      }
    }
    for (int j = 0; j < nx_; ++j) {
      for (int i = j; i < nx_; ++i) h.add(stateIndex(N_) + i, stateIndex(N_) + j);
    }
    // u_N (piecewise-linear inputs): its own block, and its T and parameter rows.
    if (linear_) {
      for (int j = 0; j < nu_; ++j) {
        for (int i = j; i < nu_; ++i) h.add(inputIndex(N_) + i, inputIndex(N_) + j);
      }
      if (free_) {
        for (int j = 0; j < nu_; ++j) h.add(finalTimeIndex(), inputIndex(N_) + j);
      }
      for (int q = 0; q < npf_; ++q) {
        for (int j = 0; j < nu_; ++j) h.add(parameterIndex(q), inputIndex(N_) + j);
      }
    }
    // A Mayer term phi(x_N, T) couples T with x_N.
    if (free_ && has_mayer_) {
      for (int j = 0; j < nx_; ++j) h.add(finalTimeIndex(), stateIndex(N_) + j);
    }
    if (free_) h.add(finalTimeIndex(), finalTimeIndex());
    // The free parameters' rows: with T, then among themselves (lower triangle).
    for (int q = 0; q < npf_; ++q) {
      if (free_) h.add(parameterIndex(q), finalTimeIndex());
      for (int r = 0; r <= q; ++r) h.add(parameterIndex(q), parameterIndex(r));
    }
    setHessianPattern(std::move(h));
  }
}

}  // namespace octane::formulations
