# OpenBLAS behind this one folder, its own target octane::blas: the dense kernels of the Riccati
# recursion at the sizes of one stage (triangular product, symmetric rank update, Cholesky).
# Debian's OpenBLAS picks its kernels for the CPU it is loaded on (AVX2, AVX-512, ...), so the
# portable build runs them at the machine's speed. The serial build of OpenBLAS is linked: it
# starts no threads of its own beside the caller's (the qLPV-NMPC's and DMS's OpenMP lanes).
# OpenBLAS is PRIVATE.
octane_add_library(blas SOURCES
  src/dense_kernels.cpp
)
target_include_directories(octane_blas PRIVATE ${OPENBLAS_INCLUDE_DIR})
target_link_libraries(octane_blas PUBLIC octane_core PRIVATE ${OPENBLAS_LIBRARY})
