# Small dense convex QP solver (own code, Goldfarb-Idnani dual active set): equalities + bounds.
octane_add_sources(octane_solvers SOURCES
  src/dense_qp_solver.cpp
)
