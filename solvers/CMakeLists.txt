# octane::solvers — solver backends. They see problems in octane's own types, never models.
# One sub-folder per backend; each third-party library sits behind exactly one of them:
#   riccati/    discrete algebraic and finite-horizon Riccati equations (own code)
octane_add_library(solvers)
target_link_libraries(octane_solvers PUBLIC octane_core)
add_subdirectory(riccati)
