# SuiteSparse behind this one folder, its own target octane::sparse: the sparse-KKT backend of the
# LTV-MPC QP (CHOLMOD LDL^T). SuiteSparse is PRIVATE. Without SuiteSparse (OCTANE_HAVE_SUITESPARSE
# off: the libraries were not found, or -DOCTANE_WITH_SUITESPARSE=OFF) the target is a stub with
# the same interface whose factory and solvers say that SuiteSparse is not available in this build.
if(OCTANE_HAVE_SUITESPARSE)
  octane_add_library(sparse SOURCES
    src/sparse_kkt_ipm.cpp
  )
  target_include_directories(octane_sparse PRIVATE ${SUITESPARSE_INCLUDE_DIR})
  target_link_libraries(octane_sparse PUBLIC octane_solvers PRIVATE
    ${CHOLMOD_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
else()
  octane_add_library(sparse SOURCES
    src/sparse_kkt_unavailable.cpp
  )
  target_link_libraries(octane_sparse PUBLIC octane_solvers)
endif()
