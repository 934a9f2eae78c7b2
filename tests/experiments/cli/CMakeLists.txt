# End-to-end tests of the `octane` program (run as a child process).
octane_add_test(test_experiments_cli SOURCES cli_test.cpp sweep_cli_test.cpp sweep_integrity_test.cpp
  sweep_sharing_test.cpp replay_cli_test.cpp plugin_cli_test.cpp LIBS octane_experiments)
add_dependencies(test_experiments_cli octane_cli)
# The test plug-ins of tests/experiments/harness/plugins, loaded into the `octane` program.
foreach(plugin test_plugin test_plugin_variant test_plugin_builtin_clash test_plugin_wrong_abi
        test_plugin_no_entry)
  string(TOUPPER ${plugin} macro)
  target_compile_definitions(test_experiments_cli PRIVATE ${macro}="$<TARGET_FILE:${plugin}>")
  add_dependencies(test_experiments_cli ${plugin})
endforeach()
target_compile_definitions(test_experiments_cli PRIVATE OCTANE_CLI="$<TARGET_FILE:octane_cli>")
target_include_directories(test_experiments_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/experiments)
target_compile_definitions(test_experiments_cli PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A sweep on a real single-node Slurm cluster (slurm-wlm and munge; needs root). The fixture
# starts munged, slurmctld and slurmd from a generated configuration and stops them afterwards;
# if they do not come up, the setup test fails and the Slurm test is reported as not run (a
# failure), never skipped.
set(OCTANE_SLURM_CLUSTER ${CMAKE_CURRENT_BINARY_DIR}/slurm_cluster)
add_test(NAME slurm_cluster_start
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/cluster.sh start ${OCTANE_SLURM_CLUSTER})
set_tests_properties(slurm_cluster_start PROPERTIES FIXTURES_SETUP slurm TIMEOUT 60 LABELS slurm)
add_test(NAME slurm_cluster_stop
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/cluster.sh stop ${OCTANE_SLURM_CLUSTER})
set_tests_properties(slurm_cluster_stop PROPERTIES FIXTURES_CLEANUP slurm TIMEOUT 60 LABELS slurm)
add_test(NAME slurm_sweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:octane_cli>
          ${OCTANE_SLURM_CLUSTER} ${CMAKE_CURRENT_BINARY_DIR}/slurm_sweep)
set_tests_properties(slurm_sweep PROPERTIES FIXTURES_REQUIRED slurm TIMEOUT 120 LABELS slurm)
