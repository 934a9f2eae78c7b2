# Google Benchmark binaries. Each one's smallest case also runs under CTest as a smoke test
# (label benchmark-smoke); results with the commands that produced them: RESULTS.md.
find_package(benchmark REQUIRED)

# LTV-MPC QP backends (solvers/qp, solvers/sparse).
octane_add_benchmark(qp_benchmark SOURCES qp_benchmark.cpp LIBS octane_solvers
  SMOKE_FILTER "BM_RiccatiIpmSolve/5$")
