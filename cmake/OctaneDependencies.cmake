# Every third-party dependency of octane, found once. Each one is used behind a single adapter
# folder (see README "Layout"); scripts/install-deps.sh installs the matching Debian packages.
# Keep this list, scripts/debian-packages.txt and cmake/octaneConfig.cmake.in in step.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)        # everywhere: linear algebra
find_package(toml11 REQUIRED)                      # experiments: TOML experiment files
find_package(nlohmann_json 3 REQUIRED)             # experiments: run metadata (JSON)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)   # experiments: content hashes of sweep points
find_package(CLI11 REQUIRED)                       # experiments/cli: the `octane` program
find_package(urdfdom REQUIRED)                     # models/urdf: URDF robot descriptions
find_package(OpenMP REQUIRED COMPONENTS CXX)       # formulations: intervals integrated in parallel (GCC's libgomp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)   # solvers/ipopt (Ipopt with MUMPS)
# OpenBLAS, its serial build (Debian's libopenblas-serial-dev, in a folder of its own beside the
# pthread and OpenMP builds): solvers/blas, the Riccati recursion's dense kernels.
find_path(OPENBLAS_INCLUDE_DIR f77blas.h
  PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)
find_library(OPENBLAS_LIBRARY openblas
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)

# The optional adapters (docs/architecture.md, "An adapter may be optional"): without its library
# (not found, or -DOCTANE_WITH_<NAME>=OFF) octane::<adapter> builds as a stub with the same
# interface that says the library is not available in this build. OCTANE_HAVE_<NAME> says which;
# the installed package (cmake/octaneConfig.cmake.in) asks only for the libraries used.
# octane_optional_adapter(<NAME> <adapter> <library> <debian package> <found> [<version>]):
# reports the choice and refuses a test build with a stub (the test suite needs every adapter).
function(octane_optional_adapter name adapter library package found)
  if(NOT OCTANE_WITH_${name})
    set(found "not looked for")
  elseif(NOT found)
    set(found "not found")
  else()
    set(found "found")
  endif()
  if(OCTANE_HAVE_${name})
    message(STATUS "octane::${adapter}: ${library} ${ARGN}")
  else()
    message(STATUS "octane::${adapter}: ${library} not used (OCTANE_WITH_${name}="
                   "${OCTANE_WITH_${name}}, ${package}: ${found}); the adapter is a stub")
    if(OCTANE_BUILD_TESTS)
      message(FATAL_ERROR "The test suite needs every adapter: install ${package}, or configure "
                          "with -DOCTANE_BUILD_TESTS=OFF to build octane without ${library}")
    endif()
  endif()
endfunction()

# solvers/nlopt: NLopt (SLSQP, COBYLA).
option(OCTANE_WITH_NLOPT "Build the NLopt adapter (when NLopt is found)" ON)
set(OCTANE_HAVE_NLOPT OFF)
if(OCTANE_WITH_NLOPT)
  find_package(NLopt QUIET)
  if(NLopt_FOUND)
    set(OCTANE_HAVE_NLOPT ON)
  endif()
endif()
octane_optional_adapter(NLOPT nlopt NLopt libnlopt-cxx-dev "${NLopt_FOUND}" ${NLopt_VERSION})

# solvers/sundials: SUNDIALS CVODE(S), the plant simulator's and DMS's integrator.
option(OCTANE_WITH_SUNDIALS "Build the SUNDIALS adapter (when SUNDIALS is found)" ON)
set(OCTANE_HAVE_SUNDIALS OFF)
if(OCTANE_WITH_SUNDIALS)
  find_package(SUNDIALS 6 QUIET)
  if(SUNDIALS_FOUND)
    set(OCTANE_HAVE_SUNDIALS ON)
  endif()
endif()
octane_optional_adapter(SUNDIALS sundials SUNDIALS libsundials-dev "${SUNDIALS_FOUND}"
                        ${SUNDIALS_VERSION})

# solvers/sparse: SuiteSparse's CHOLMOD (the sparse-KKT QP backend). SuiteSparse 5 (Debian 12)
# ships no CMake package: the headers and libraries are found one by one.
option(OCTANE_WITH_SUITESPARSE "Build the SuiteSparse adapter (when SuiteSparse is found)" ON)
set(OCTANE_HAVE_SUITESPARSE OFF)
set(_octane_suitesparse_found OFF)
if(OCTANE_WITH_SUITESPARSE)
  find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  find_library(AMD_LIBRARY amd)
  find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  if(SUITESPARSE_INCLUDE_DIR AND CHOLMOD_LIBRARY AND AMD_LIBRARY AND SUITESPARSECONFIG_LIBRARY)
    set(_octane_suitesparse_found ON)
    set(OCTANE_HAVE_SUITESPARSE ON)
  endif()
endif()
octane_optional_adapter(SUITESPARSE sparse SuiteSparse libsuitesparse-dev
                        ${_octane_suitesparse_found} "(CHOLMOD: ${CHOLMOD_LIBRARY})")

# MuJoCo is an independent engine used only by tests and benchmarks (validation of the models);
# a library-only build and the installed package never ask for it. Debian's CMake package of
# MuJoCo (libmujoco-dev) needs qhull's (libqhull-dev). The test suite needs it; the benchmarks
# leave out their two comparisons with MuJoCo without it.
set(OCTANE_HAVE_MUJOCO OFF)
if(OCTANE_BUILD_TESTS OR OCTANE_BUILD_BENCHMARKS)
  find_package(mujoco QUIET)
  if(mujoco_FOUND)
    set(OCTANE_HAVE_MUJOCO ON)
  elseif(OCTANE_BUILD_TESTS)
    message(FATAL_ERROR "The test suite compares the models with MuJoCo: install libmujoco-dev "
                        "and libqhull-dev (its CMake package needs qhull's), or configure with "
                        "-DOCTANE_BUILD_TESTS=OFF")
  else()
    message(STATUS "MuJoCo not found (libmujoco-dev, libqhull-dev): the benchmarks against "
                   "MuJoCo are left out")
  endif()
endif()
