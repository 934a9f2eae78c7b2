# Every third-party dependency of octane, found once. Each one is used behind a single adapter
# folder (see README "Layout"); scripts/install-deps.sh installs the matching Debian packages.
# Keep this list, scripts/install-deps.sh and cmake/octaneConfig.cmake.in in step.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)        # everywhere: linear algebra
find_package(SUNDIALS 6 REQUIRED)                  # solvers/sundials: CVODE(S)
find_package(toml11 REQUIRED)                      # experiments/config: TOML experiment files
find_package(nlohmann_json 3 REQUIRED)             # experiments/recorder: run metadata (JSON)
find_package(CLI11 REQUIRED)                       # experiments/cli: the `octane` program
