# The generic types of experiment files, which work on every model: models (double_integrator,
# cart_pole, urdf), the references (constant, waypoints, csv, step, sinusoid, optimal), the lqr,
# qlpv_nmpc and dms controllers, and [dump].
octane_add_library(builtin SOURCES
  src/builtin_types.cpp
  src/references.cpp
)
target_link_libraries(octane_builtin PUBLIC octane_harness octane_records octane_solvers
                      octane_sundials
                      PRIVATE octane_models octane_urdf octane_formulations octane_ipopt
                      octane_nlopt octane_sparse)
