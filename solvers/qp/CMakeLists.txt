# Structured LTV-MPC QP: problem type, the QP interface, the shared interior-point method and its
# Riccati backend (own code; its dense kernels from solvers/blas). The sparse-KKT backend lives in
# solvers/sparse.
octane_add_sources(octane_solvers SOURCES
  src/ltv_qp.cpp
  src/qp_solver.cpp
  src/interior_point.cpp
  src/riccati_ipm.cpp
  src/ltv_qp_nlp.cpp
)
