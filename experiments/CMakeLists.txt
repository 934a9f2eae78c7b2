# octane::experiments — everything that runs controllers in closed loop, one folder (and one
# target) per role, each depending only on those listed before it:
#   harness/    octane::harness   the closed loop: plant simulator, faults, runner, recorder,
#                                 metrics, comparison tables; experiment files (TOML, the type
#                                 registry, --set overrides, run attachments), progress
#   records/    octane::records   problem dumps ([dump]) and their replay           (harness)
#   builtin/    octane::builtin   the generic model, reference and controller types (harness, records)
#   batch/      octane::batch     sweeps, shards, Slurm job arrays, merged tables    (harness)
#   rover/      octane::rover     the paper's application: the rover system and its quasi-LPV
#                                 realisation, the paper's constants and load reference, its
#                                 problem, controllers, registry types and analysis
#                                 (harness, builtin)
#   cli/        the `octane` program: parses arguments, calls the libraries above
#   configs/    experiment files run by `make paper` and the examples
# octane::experiments links them all (and the layers below).
add_subdirectory(harness)
add_subdirectory(records)
add_subdirectory(builtin)
add_subdirectory(batch)
add_subdirectory(rover)

add_library(octane_experiments INTERFACE)
add_library(octane::experiments ALIAS octane_experiments)
set_target_properties(octane_experiments PROPERTIES EXPORT_NAME experiments)
target_link_libraries(octane_experiments INTERFACE octane_harness octane_records octane_builtin
                      octane_batch octane_rover octane_core octane_models octane_urdf octane_solvers
                      octane_formulations octane_sundials octane_ipopt octane_nlopt octane_sparse)
set_property(GLOBAL APPEND PROPERTY OCTANE_LIBRARIES octane_experiments)

add_subdirectory(cli)
