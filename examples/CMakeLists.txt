# Example drivers, built against the in-tree targets (examples/external_driver is not part of
# this: tests/install builds it against the installed package). Each has a CTest smoke run at its
# smallest setting so that it cannot rot.
foreach(example goddard_rocket robot_arm cartpole_swingup)
  add_executable(example_${example} ${example}/main.cpp)
  set_target_properties(example_${example} PROPERTIES OUTPUT_NAME ${example})
  target_link_libraries(example_${example} PRIVATE octane_formulations octane_models
    octane_experiments CLI11::CLI11)
  octane_set_warnings(example_${example})
endforeach()

# DMS-Ipopt on the paper's rover system (docs/dms_rover.md).
add_executable(example_rover_dms rover_dms/main.cpp)
set_target_properties(example_rover_dms PROPERTIES OUTPUT_NAME rover_dms)
target_link_libraries(example_rover_dms PRIVATE octane_formulations octane_models
  octane_rover CLI11::CLI11)
octane_set_warnings(example_rover_dms)

if(OCTANE_BUILD_TESTS)
  enable_testing()  # the top level enables testing only after this directory
  add_test(NAME example_goddard_rocket_smoke
           COMMAND example_goddard_rocket --intervals 20,40)
  add_test(NAME example_robot_arm_smoke COMMAND example_robot_arm --intervals 20,40)
  add_test(NAME example_cartpole_swingup_smoke
           COMMAND example_cartpole_swingup --intervals 40 --mpc-horizon 20 --duration 0.5)
  set_tests_properties(example_goddard_rocket_smoke example_robot_arm_smoke
                       example_cartpole_swingup_smoke PROPERTIES TIMEOUT 120 LABELS example)
  add_test(NAME example_rover_dms_smoke COMMAND example_rover_dms --intervals 1 --integrator rk4)
  set_tests_properties(example_rover_dms_smoke PROPERTIES TIMEOUT 120 LABELS example)
  # A missing --start-state file is a clear error, not a crash.
  add_test(NAME example_rover_dms_bad_start_state
           COMMAND example_rover_dms --intervals 1 --integrator rk4 --start-time 1
                   --start-state no_such_run/trajectory.csv)
  set_tests_properties(example_rover_dms_bad_start_state PROPERTIES TIMEOUT 60 LABELS example
                       PASS_REGULAR_EXPRESSION "--start-state: 'no_such_run/trajectory.csv': cannot open the trajectory file")
endif()
