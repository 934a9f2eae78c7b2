# octane::solvers — solver backends. They see problems in octane's own types, never models.
# One sub-folder per backend. The own solvers form octane::solvers; each third-party library sits
# behind exactly one adapter folder, which is its own target with the library PRIVATE
# (octane::sundials, octane::ipopt, octane::nlopt, octane::sparse, octane::blas):
#   blas/       OpenBLAS: the dense kernels of the QP's Riccati recursion
#   riccati/    discrete algebraic and finite-horizon Riccati equations (own code)
#   sundials/   SUNDIALS CVODE(S): integration with forward sensitivities
#   qp/         structured QP interface and the Riccati interior-point solver (own code)
#   sparse/     sparse linear algebra over SuiteSparse (sparse-KKT QP backend)
#   ipopt/      Ipopt adapter for the NLP interface
#   nlopt/      NLopt adapter for the NLP interface
#   dense_qp/   small dense equality- and bound-constrained QPs, exact active set (own code)
octane_add_library(solvers)
target_link_libraries(octane_solvers PUBLIC octane_core)
add_subdirectory(blas)
target_link_libraries(octane_solvers PRIVATE octane_blas)
add_subdirectory(riccati)
add_subdirectory(sundials)
add_subdirectory(qp)
add_subdirectory(sparse)
add_subdirectory(ipopt)
add_subdirectory(nlopt)
add_subdirectory(dense_qp)
