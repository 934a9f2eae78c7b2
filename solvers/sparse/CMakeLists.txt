# SuiteSparse behind this one folder, its own target octane::sparse: the sparse-KKT backend of the
# LTV-MPC QP (CHOLMOD LDL^T). SuiteSparse is PRIVATE.
octane_add_library(sparse SOURCES
  src/sparse_kkt_ipm.cpp
)
target_include_directories(octane_sparse PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(octane_sparse PUBLIC octane_solvers PRIVATE
  ${CHOLMOD_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
