#pragma once
/// @file
/// Mesh continuation for direct multiple shooting: a coarse transcription's solution (primal and
/// multipliers) interpolated onto a finer one of the same problem, and the two solves in one call.

#include "octane/core/nlp.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

namespace octane::formulations {

/// Mesh continuation: the solution of `coarse` (N_c intervals) as the start of `fine` (N_f
/// intervals) of the same problem. Time is normalised to s = t / T in [0, 1]. Primal: the
/// states are interpolated linearly between the coarse nodes, each fine interval holds the
/// coarse input held at its midpoint, and a free T is copied. Multipliers (when coarse_result
/// has them): the continuity rows' (the costate at the interval's end, independent of the mesh)
/// are interpolated linearly in s; the integral and terminal rows' are copied; the per-node
/// path rows' and the bound multipliers of x_1..x_{N-1} and u_k (a measure over time: each
/// node carries its interval's share) are the nearest coarse node's times N_c / N_f; x_0's and
/// x_N's are copied. Sets fine's initial guess (and, when coarse's x_0 is fixed, fine's x_0)
/// and returns the multiplier guess as an NlpResult for a warm-starting solver. octane::Error
/// when the two NLPs differ in nx, nu, the kind of final time or the constraint layout per node,
/// or coarse_result does not fit coarse.
NlpResult interpolateSolution(const MultipleShootingNlp& coarse, const NlpResult& coarse_result,
                              MultipleShootingNlp& fine);

struct MeshContinuationResult {
  NlpResult coarse;
  NlpResult fine;
};

/// One call: solves `coarse` (from its own initial guess) with coarse_solver, interpolates its
/// solution onto `fine` (interpolateSolution) and solves `fine` from there with fine_solver
/// (which uses the multipliers when it warm-starts, e.g. IpoptSettings::warm_start). The two
/// NLPs are transcriptions of two problems that differ in the horizon N only, e.g. made by one
/// function of N.
MeshContinuationResult solveWithMeshContinuation(MultipleShootingNlp& coarse,
                                                 NlpSolver& coarse_solver,
                                                 MultipleShootingNlp& fine, NlpSolver& fine_solver);

}  // namespace octane::formulations
