# Every third-party dependency of octane, found once. Each one is used behind a single adapter
# folder (see README "Layout"); scripts/install-deps.sh installs the matching Debian packages.
# Keep this list, scripts/debian-packages.txt and cmake/octaneConfig.cmake.in in step.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)        # everywhere: linear algebra
find_package(SUNDIALS 6 REQUIRED)                  # solvers/sundials: CVODE(S)
find_package(toml11 REQUIRED)                      # experiments: TOML experiment files
find_package(nlohmann_json 3 REQUIRED)             # experiments: run metadata (JSON)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)   # experiments: content hashes of sweep points
find_package(CLI11 REQUIRED)                       # experiments/cli: the `octane` program
# solvers/nlopt is optional: without NLopt octane::nlopt builds as a stub that says so.
option(OCTANE_WITH_NLOPT "Build the NLopt adapter (when NLopt is found)" ON)
set(OCTANE_HAVE_NLOPT OFF)
if(OCTANE_WITH_NLOPT)
  find_package(NLopt QUIET)
  if(NLopt_FOUND)
    set(OCTANE_HAVE_NLOPT ON)
  endif()
endif()
if(OCTANE_HAVE_NLOPT)
  message(STATUS "octane::nlopt: NLopt ${NLopt_VERSION}")
else()
  message(STATUS "octane::nlopt: NLopt not used (OCTANE_WITH_NLOPT=${OCTANE_WITH_NLOPT}, "
                 "libnlopt-cxx-dev found: ${NLopt_FOUND}); the adapter is a stub")
  if(OCTANE_BUILD_TESTS)
    message(FATAL_ERROR "The test suite needs every adapter: install libnlopt-cxx-dev, or "
                        "configure with -DOCTANE_BUILD_TESTS=OFF to build octane without NLopt")
  endif()
endif()
find_package(urdfdom REQUIRED)                     # models/urdf: URDF robot descriptions
find_package(OpenMP REQUIRED COMPONENTS CXX)       # formulations: intervals integrated in parallel (GCC's libgomp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)   # solvers/ipopt (Ipopt with MUMPS)
# SuiteSparse 5 (Debian 12) ships no CMake package: solvers/sparse finds CHOLMOD/UMFPACK/AMD.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
# OpenBLAS, its serial build (Debian's libopenblas-serial-dev, in a folder of its own beside the
# pthread and OpenMP builds): solvers/blas, the Riccati recursion's dense kernels.
find_path(OPENBLAS_INCLUDE_DIR f77blas.h
  PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)
find_library(OPENBLAS_LIBRARY openblas
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)
# MuJoCo is an independent engine used only by tests and benchmarks (validation of the models).
if(OCTANE_BUILD_TESTS OR OCTANE_BUILD_BENCHMARKS)
  find_package(mujoco REQUIRED)
endif()
