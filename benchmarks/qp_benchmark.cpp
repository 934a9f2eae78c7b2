// LTV-MPC QP benchmarks at the size of the paper's qLPV-NMPC (nx = 40, nu = 20, 12 outputs,
// box bounds on u): Riccati IPM solve time against N, its flop rate against Eigen's dense GEMM
// and OpenBLAS' (whose kernels the square-root recursion uses) measured in the same binary, and
// the sparse-KKT backend beside it; Ipopt's iteration count on the same horizon sweep.

#include <benchmark/benchmark.h>

#include <random>

#include "octane/solvers/blas/dense_kernels.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/qp/ltv_qp_nlp.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
using namespace octane::solvers;

constexpr int kNx = 40, kNu = 20, kNz = 12;

LtvQp paperSizedQp(int N, bool output_bounds = false) {
  LtvQpDimensions d;
  d.N = N;
  d.nx = kNx;
  d.nu = kNu;
  d.nz = kNz;
  d.ng = output_bounds ? kNz : 0;
  LtvQp qp(d);
  std::mt19937 gen(42);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    return Matrix(Matrix::NullaryExpr(r, c, [&] { return U(gen); }));
  };
  // Marginally stable like a discretised mechanical system (identity plus a small skew part and
  // light damping): the horizon can grow without the problem becoming ill-conditioned.
  const Matrix M = rnd(kNx, kNx);
  const Matrix A0 = 0.99 * Matrix::Identity(kNx, kNx) + 0.01 * (M - M.transpose());
  const Matrix B0 = 0.1 * rnd(kNx, kNu);
  for (int k = 0; k < N; ++k) {
    LtvQpStage& s = qp.stage(k);
    // Time-varying: the qLPV model is re-linearised along the predicted trajectory.
    s.A = A0 + 0.005 * rnd(kNx, kNx);
    s.B = B0 + 0.01 * rnd(kNx, kNu);
    s.c = 0.01 * rnd(kNx, 1);
    s.Q = Matrix::Identity(kNx, kNx);
    s.R = 0.1 * Matrix::Identity(kNu, kNu);
    s.Cz = 0.2 * rnd(kNz, kNx);
    s.Dz = rnd(kNz, kNu);
    s.W = 0.1 * Matrix::Identity(kNz, kNz);
    s.z_ref = 0.5 * rnd(kNz, 1);
    s.u_lb.setConstant(-0.5);
    s.u_ub.setConstant(0.5);
    if (output_bounds) {  // |z| <= 0.8 as general rows (contact-wrench limits)
      s.G = s.Cz;
      s.H = s.Dz;
      s.d_lo.setConstant(-0.8);
      s.d_hi.setConstant(0.8);
    }
  }
  qp.terminal().Q = 10.0 * Matrix::Identity(kNx, kNx);
  qp.x0() = 2.0 * rnd(kNx, 1);
  return qp;
}

// Eigen's dense matrix product at the block size of the recursion (nx + nu = 60).
void BM_DenseGemm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Matrix A = Matrix::Random(n, n), B = Matrix::Random(n, n);
  Matrix C = Matrix::Zero(n, n);
  for (auto _ : state) {
    C.noalias() += A * B;
    benchmark::DoNotOptimize(C.data());
    benchmark::ClobberMemory();
  }
  state.counters["flops"] =
      benchmark::Counter(2.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DenseGemm)->Arg(40)->Arg(60);

// The same product by OpenBLAS (dgemm), the library of the Riccati recursion's kernels.
void BM_BlasGemm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Matrix A = Matrix::Random(n, n), B = Matrix::Random(n, n);
  Matrix C = Matrix::Zero(n, n);
  for (auto _ : state) {
    octane::solvers::blas::multiplyAdd(A, B, C);
    benchmark::DoNotOptimize(C.data());
    benchmark::ClobberMemory();
  }
  state.counters["flops"] =
      benchmark::Counter(2.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(octane::solvers::blas::kernelName());
}
BENCHMARK(BM_BlasGemm)->Arg(40)->Arg(60);

// One Cholesky factorisation of a stage matrix of the recursion (order nx + nu = 60) and of its
// blocks, by blas::choleskyLower, with the copy of the matrix it overwrites (BM_BlasCopy alone).
Matrix stageMatrix(int n) {
  const Matrix X = Matrix::Random(n + 3, n);
  return X.transpose() * X + Matrix::Identity(n, n);
}
void stageCholesky(benchmark::State& state, bool factor) {
  const int n = static_cast<int>(state.range(0));
  const Matrix S = stageMatrix(n);
  Matrix F = S;
  for (auto _ : state) {
    F = S;
    if (factor) benchmark::DoNotOptimize(octane::solvers::blas::choleskyLower(F));
    benchmark::DoNotOptimize(F.data());
    benchmark::ClobberMemory();
  }
  if (factor) {
    state.counters["flops"] =
        benchmark::Counter(n * n * n / 3.0, benchmark::Counter::kIsIterationInvariantRate);
  }
}
void BM_BlasCholesky(benchmark::State& state) { stageCholesky(state, true); }
BENCHMARK(BM_BlasCholesky)->Arg(20)->Arg(40)->Arg(60);
void BM_BlasCopy(benchmark::State& state) { stageCholesky(state, false); }
BENCHMARK(BM_BlasCopy)->Arg(60);

template <typename Solver>
void solveBenchmark(benchmark::State& state, bool warm, double tolerance = 1e-9,
                    bool output_bounds = false, bool loose_bounds = false,
                    bool try_unconstrained = false, bool try_active_set = false) {
  const int N = static_cast<int>(state.range(0));
  LtvQp qp = paperSizedQp(N, output_bounds);
  if (loose_bounds) {  // inputs bounded 100x wider: no bound is active at the optimum
    for (int k = 0; k < N; ++k) {
      qp.stage(k).u_lb *= 100.0;
      qp.stage(k).u_ub *= 100.0;
    }
  }
  QpSettings settings;
  settings.warm_start = warm;
  settings.try_unconstrained = try_unconstrained;
  settings.try_active_set = try_active_set;
  settings.tol_stationarity = tolerance;
  settings.tol_primal = tolerance;
  settings.tol_complementarity = tolerance;
  Solver solver(qp.dims(), settings);
  QpResult r;
  solver.solve(qp, r);
  const Vector x0 = qp.x0();
  std::mt19937 gen(1);
  std::normal_distribution<double> n01;
  long iterations = 0, solves = 0, by_active_set = 0;
  bool ok = true;
  for (auto _ : state) {
    if (warm) {
      state.PauseTiming();
      for (int i = 0; i < kNx; ++i) qp.x0()[i] = x0[i] + 0.02 * n01(gen);
      state.ResumeTiming();
    }
    solver.solve(qp, r);
    iterations += r.iterations + r.discarded_factorisations;
    by_active_set += r.active_set ? 1 : 0;
    ++solves;
    ok = ok && r.status == octane::SolveStatus::Success;
  }
  if (!ok) state.SkipWithError("QP solve did not succeed");
  const double it_per_solve = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["ipm_iters"] = it_per_solve;  // factorisations, a rejected check's included
  if (try_active_set) {
    state.counters["by_active_set"] =
        static_cast<double>(by_active_set) / static_cast<double>(solves);
  }
  // Flops counted: the Riccati factorisations only (one per IPM iteration), a lower bound.
  state.counters["flops"] =
      benchmark::Counter(it_per_solve * RiccatiNewtonSolver::factorFlops(qp.dims()),
                         benchmark::Counter::kIsIterationInvariantRate);
  // Seconds per IPM iteration (CPU time of the benchmark / IPM iterations).
  state.counters["s_per_ipm_iter"] = benchmark::Counter(
      it_per_solve, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_RiccatiIpmSolve(benchmark::State& state) { solveBenchmark<RiccatiIpmSolver>(state, false); }
BENCHMARK(BM_RiccatiIpmSolve)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Unit(benchmark::kMicrosecond);

// The horizon sweep of one problem: the stages of BM_RiccatiIpmSolve/N (stage k the same for
// every N) and eight initial states of their own generator, the same for every N, solved cold in
// turn. One instance per N, as above, draws x0 after the stages, so x0 changes with N and its
// iteration count (10-12) varies from instance to instance; the mean over eight states leaves
// the growth with N that belongs to the horizon.
// The eight initial states of the horizon sweep (columns), the same for every N.
Matrix horizonInitialStates() {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return 2.0 * Matrix::NullaryExpr(kNx, 8, [&] { return U(gen); });
}

void BM_RiccatiIpmHorizon(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  LtvQp qp = paperSizedQp(N);
  const Matrix x0s = horizonInitialStates();
  RiccatiIpmSolver solver(qp.dims(), QpSettings{});
  QpResult r;
  long iterations = 0, solves = 0;
  bool ok = true;
  for (auto _ : state) {
    qp.x0() = x0s.col(solves % x0s.cols());
    solver.solve(qp, r);
    iterations += r.iterations;
    ++solves;
    ok = ok && r.status == octane::SolveStatus::Success;
  }
  if (!ok) state.SkipWithError("QP solve did not succeed");
  const double it_per_solve = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["ipm_iters"] = it_per_solve;
  state.counters["s_per_ipm_iter"] = benchmark::Counter(
      it_per_solve, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RiccatiIpmHorizon)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Iterations(64)
    ->Unit(benchmark::kMicrosecond);

// The same eight solves per N through Ipopt (LtvQpNlp, exact Hessian, MUMPS, tolerances 1e-9):
// an independent interior point's iteration count against the horizon, for comparison with
// ipm_iters above. Its time is not the point (a general sparse NLP solver).
void BM_IpoptHorizonIterations(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  LtvQp qp = paperSizedQp(N);
  const Matrix x0s = horizonInitialStates();
  IpoptSettings settings;
  settings.tolerance = 1e-9;
  settings.constraint_tolerance = 1e-9;
  settings.hessian = IpoptHessian::Exact;
  IpoptSolver ipopt(settings);
  long iterations = 0, solves = 0;
  bool ok = true;
  for (auto _ : state) {
    qp.x0() = x0s.col(solves % x0s.cols());
    LtvQpNlp nlp(qp);
    const octane::NlpResult r = ipopt.solve(nlp);
    iterations += r.iterations;
    ++solves;
    ok = ok && r.status == octane::SolveStatus::Success;
  }
  if (!ok) state.SkipWithError("Ipopt did not succeed");
  state.counters["ipm_iters"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_IpoptHorizonIterations)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Iterations(8)
    ->Unit(benchmark::kMillisecond);

void BM_RiccatiIpmSolveWarm(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, true);
}
BENCHMARK(BM_RiccatiIpmSolveWarm)->Arg(20)->Unit(benchmark::kMicrosecond);

// Tolerances of 1e-6 (typical for MPC) instead of the default 1e-9.
void BM_RiccatiIpmSolveTol6(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, false, 1e-6);
}
BENCHMARK(BM_RiccatiIpmSolveTol6)->Arg(20)->Unit(benchmark::kMicrosecond);
void BM_RiccatiIpmSolveWarmTol6(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, true, 1e-6);
}
BENCHMARK(BM_RiccatiIpmSolveWarmTol6)->Arg(20)->Unit(benchmark::kMicrosecond);

// The same with the 12 outputs bounded (general rows).
void BM_RiccatiIpmSolveOutputBounds(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, false, 1e-9, true);
}
BENCHMARK(BM_RiccatiIpmSolveOutputBounds)->Arg(20)->Unit(benchmark::kMicrosecond);

// Bounds that never bind (the MPC away from its limits), warm at 1e-6 like the qLPV-NMPC: the
// interior point against QpSettings::try_unconstrained's one factorisation.
void BM_RiccatiInactiveBoundsIpm(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, true, 1e-6, false, true, false);
}
BENCHMARK(BM_RiccatiInactiveBoundsIpm)->Arg(20)->Unit(benchmark::kMicrosecond);
void BM_RiccatiInactiveBoundsCheck(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, true, 1e-6, false, true, true);
}
BENCHMARK(BM_RiccatiInactiveBoundsCheck)->Arg(20)->Unit(benchmark::kMicrosecond);

// Binding bounds, warm at 1e-6 as WarmTol6, with QpSettings::try_active_set: the previous
// solution's active rows held at their bounds, then the interior point only if that fails.
void BM_RiccatiActiveSetCheck(benchmark::State& state) {
  solveBenchmark<RiccatiIpmSolver>(state, true, 1e-6, false, false, false, true);
}
BENCHMARK(BM_RiccatiActiveSetCheck)->Arg(20)->Unit(benchmark::kMicrosecond);

void BM_SparseKktIpmSolve(benchmark::State& state) {
  solveBenchmark<SparseKktIpmSolver>(state, false);
}
BENCHMARK(BM_SparseKktIpmSolve)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

// A Newton system on the stages of qp with identity Hessian blocks, for the backend alone.
NewtonSystem identityNewtonSystem(const LtvQp& qp) {
  NewtonSystem sys(qp.dims());
  for (int k = 0; k <= qp.dims().N; ++k) sys.Hxx[static_cast<std::size_t>(k)].setIdentity();
  for (int k = 0; k < qp.dims().N; ++k) sys.Huu[static_cast<std::size_t>(k)].setIdentity();
  return sys;
}

// One Riccati factorisation alone (the counted kernel), at three horizons: its time per stage.
void BM_RiccatiFactor(benchmark::State& state) {
  const LtvQp qp = paperSizedQp(static_cast<int>(state.range(0)));
  const NewtonSystem sys = identityNewtonSystem(qp);
  RiccatiNewtonSolver riccati(qp.dims());
  for (auto _ : state) {
    benchmark::DoNotOptimize(riccati.factor(qp, sys));
  }
  state.counters["flops"] = benchmark::Counter(RiccatiNewtonSolver::factorFlops(qp.dims()),
                                               benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RiccatiFactor)->Arg(5)->Arg(20)->Arg(80)->Unit(benchmark::kMicrosecond);

// One solve (backward and forward pass) of a factorised system alone, at five horizons: the
// passes that read every stage's factors and dynamics once each, bound by memory traffic rather
// than flops, so their time per stage shows the working set leaving the caches.
void BM_RiccatiSolve(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const LtvQp qp = paperSizedQp(N);
  NewtonSystem sys = identityNewtonSystem(qp);
  sys.gx.setRandom();
  sys.gu.setRandom();
  sys.c.setRandom();
  RiccatiNewtonSolver riccati(qp.dims());
  if (!riccati.factor(qp, sys)) state.SkipWithError("factorisation failed");
  NewtonStep step(qp.dims());
  for (auto _ : state) {
    benchmark::DoNotOptimize(riccati.solve(qp, sys, step));
  }
  state.counters["s_per_stage"] = benchmark::Counter(
      N, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RiccatiSolve)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
