# SuiteSparse behind this one folder: the sparse-KKT backend of the LTV-MPC QP (CHOLMOD LDL^T).
octane_add_sources(octane_solvers SOURCES
  src/sparse_kkt_ipm.cpp
)
target_include_directories(octane_solvers PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(octane_solvers PRIVATE
  ${CHOLMOD_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
