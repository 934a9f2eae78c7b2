#include "octane/formulations/multiple_shooting/mesh_continuation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::formulations {

NlpResult interpolateSolution(const MultipleShootingNlp& coarse, const NlpResult& coarse_result,
                              MultipleShootingNlp& fine) {
  const int nx = coarse.nx();
  const int nu = coarse.nu();
  if (fine.nx() != nx || fine.nu() != nu || fine.freeFinalTime() != coarse.freeFinalTime() ||
      fine.freeParameterCount() != coarse.freeParameterCount() ||
      fine.pathRows() != coarse.pathRows() || fine.integralRows() != coarse.integralRows() ||
      fine.m() - fine.integralRows() - fine.horizon() * fine.nodeRows() !=
          coarse.m() - coarse.integralRows() - coarse.horizon() * coarse.nodeRows()) {
    throw Error("mesh continuation: NLPs '" + coarse.name() + "' and '" + fine.name() +
                "' are not transcriptions of one problem on two grids (they differ in nx, nu, "
                "the final time or the constraints)");
  }
  requireSize("mesh continuation: coarse result x", coarse_result.x.size(), coarse.n());
  if (coarse.settings().inputs != InputInterpolation::PiecewiseConstant ||
      fine.settings().inputs != InputInterpolation::PiecewiseConstant) {
    throw Error("mesh continuation: expected piecewise-constant inputs on both grids");
  }
  const int Nc = coarse.horizon();
  const int Nf = fine.horizon();
  const VectorCRef zc = coarse_result.x;
  // Linear interpolation in s of node values v(j), j = 0..nodes-1 at s_j = (j + offset) / Nc.
  auto lerp = [](double s, int Nc_, int nodes, double offset, auto&& value, VectorRef out) {
    double pos = s * Nc_ - offset;
    pos = std::clamp(pos, 0.0, static_cast<double>(nodes - 1));
    const int i = std::min(static_cast<int>(std::floor(pos)), nodes - 1);
    const int j = std::min(i + 1, nodes - 1);
    const double a = pos - i;
    out = (1.0 - a) * value(i) + a * value(j);
  };
  Matrix X(nx, Nf + 1);
  Matrix U(nu, Nf);
  for (int k = 0; k <= Nf; ++k) {
    lerp(
        static_cast<double>(k) / Nf, Nc, Nc + 1, 0.0,
        [&](int j) { return zc.segment(coarse.stateIndex(j), nx); }, X.col(k));
  }
  auto coarseInterval = [&](int k) {
    return std::min(Nc - 1, static_cast<int>(std::floor((k + 0.5) / Nf * Nc)));
  };
  for (int k = 0; k < Nf; ++k) U.col(k) = zc.segment(coarse.inputIndex(coarseInterval(k)), nu);
  const double T = coarse.freeFinalTime() ? zc[coarse.finalTimeIndex()] : 0.0;
  const Vector& lo = coarse.variableLower();
  const Vector& hi = coarse.variableUpper();
  if ((lo.head(nx).array() == hi.head(nx).array()).all()) fine.setInitialState(lo.head(nx));
  X.col(0) = fine.initialGuess().head(nx);
  fine.setInitialTrajectory(X, U, T);
  if (coarse.freeParameterCount() > 0) fine.setParameterGuess(coarse.freeParameters(zc));

  NlpResult warm;
  warm.x = fine.initialGuess();
  warm.has_multipliers = false;
  if (!coarse_result.has_multipliers || coarse_result.lambda.size() != coarse.m() ||
      coarse_result.z_lower.size() != coarse.n() || coarse_result.z_upper.size() != coarse.n()) {
    return warm;
  }
  const double share = static_cast<double>(Nc) / Nf;
  const int path = coarse.pathRows();
  warm.lambda = Vector::Zero(fine.m());
  warm.z_lower = Vector::Zero(fine.n());
  warm.z_upper = Vector::Zero(fine.n());
  for (int k = 0; k < Nf; ++k) {
    const int kc = coarseInterval(k);
    // Path rows: the nearest coarse node's share.
    warm.lambda.segment(k * fine.nodeRows(), path) =
        share * coarse_result.lambda.segment(kc * coarse.nodeRows(), path);
    // Continuity rows: the costate at the interval's end s = (k + 1) / Nf; the coarse ones sit
    // at s_j = (j + 1) / Nc.
    lerp(
        static_cast<double>(k + 1) / Nf, Nc, Nc, 1.0,
        [&](int j) { return coarse_result.lambda.segment(j * coarse.nodeRows() + path, nx); },
        warm.lambda.segment(k * fine.nodeRows() + path, nx));
  }
  const int tail_c = coarse.horizon() * coarse.nodeRows();
  const int tail_f = fine.horizon() * fine.nodeRows();
  warm.lambda.segment(tail_f, fine.m() - tail_f) =
      coarse_result.lambda.segment(tail_c, coarse.m() - tail_c);
  for (const auto* src : {&coarse_result.z_lower, &coarse_result.z_upper}) {
    Vector& dst = src == &coarse_result.z_lower ? warm.z_lower : warm.z_upper;
    for (int k = 0; k <= Nf; ++k) {
      const int kc =
          k == 0    ? 0
          : k == Nf ? Nc
                    : std::clamp(static_cast<int>(std::lround(static_cast<double>(k) / Nf * Nc)), 1,
                                 Nc - 1);
      const double f = (k == 0 || k == Nf) ? 1.0 : share;
      dst.segment(fine.stateIndex(k), nx) = f * src->segment(coarse.stateIndex(kc), nx);
    }
    for (int k = 0; k < Nf; ++k) {
      dst.segment(fine.inputIndex(k), nu) =
          share * src->segment(coarse.inputIndex(coarseInterval(k)), nu);
    }
    if (fine.freeFinalTime()) dst[fine.finalTimeIndex()] = (*src)[coarse.finalTimeIndex()];
    for (int i = 0; i < fine.freeParameterCount(); ++i) {
      dst[fine.parameterIndex(i)] = (*src)[coarse.parameterIndex(i)];
    }
  }
  warm.has_multipliers = true;
  return warm;
}

MeshContinuationResult solveWithMeshContinuation(MultipleShootingNlp& coarse,
                                                 NlpSolver& coarse_solver,
                                                 MultipleShootingNlp& fine,
                                                 NlpSolver& fine_solver) {
  MeshContinuationResult r;
  coarse_solver.solve(coarse, r.coarse);
  r.fine = interpolateSolution(coarse, r.coarse, fine);
  fine_solver.solve(fine, r.fine);
  return r;
}

}  // namespace octane::formulations
