# octane::experiments — the closed-loop harness (plant simulator, runner, recorder, metrics,
# comparison tables, TOML experiment files) and the `octane` command-line program.
#   harness/    the library part
#   rover/      the paper's application, its own target octane::rover (the rover system, its
#               controllers, problem, registry types and analysis; docs/paper.md)
#   cli/        the `octane` program (octane run CONFIG)
#   configs/    experiment files run by `make paper` and the examples
octane_add_library(experiments)
target_link_libraries(octane_experiments PUBLIC octane_core octane_models octane_urdf octane_solvers
                      octane_formulations octane_sundials octane_ipopt octane_nlopt octane_sparse)
add_subdirectory(harness)
add_subdirectory(rover)
add_subdirectory(cli)
