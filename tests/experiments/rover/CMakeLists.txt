# Tests of the rover analysis (signals, metrics, CSV) on hand-made records of the paper's system.
octane_add_test(test_experiments_rover SOURCES rover_analysis_test.cpp LIBS octane_rover)
# The paper's two-stage controllers (LS, OCA, OCA-box) on the rover system.
octane_add_test(test_rover_two_stage SOURCES two_stage_test.cpp LIBS octane_rover)
# The qLPV-NMPC on the rover system: fixed point, convergence, RTI, fallback, limits, allocation.
octane_add_test(test_rover_qlpv_mpc SOURCES rover_qlpv_mpc_test.cpp LIBS octane_rover)
# DMS-Ipopt on the rover system: contact-wrench cost derivatives, builder, a small CVODES solve.
octane_add_test(test_rover_dms SOURCES rover_dms_test.cpp LIBS octane_rover)
target_compile_definitions(test_rover_dms PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# scripts/plot_paper.py on a small generated experiment folder (Debian's python3-matplotlib;
# skipped, exit code 77, when /usr/bin/python3 lacks it).
if(EXISTS /usr/bin/python3)
  add_test(NAME plot_paper_script
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_paper_test.py
            ${PROJECT_SOURCE_DIR}/scripts/plot_paper.py)
  set_tests_properties(plot_paper_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The paper's scenario and its heavy-load variant from the experiment files make paper runs.
octane_add_test(test_paper_scenario SOURCES paper_scenario_test.cpp LIBS octane_rover)
target_compile_definitions(test_paper_scenario PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The rover system (docs/multibody.md): closed-chain dynamics and derivatives, the mecanum wheels
# of docs/system.md, its exact quasi-LPV realisation (docs/qlpv.md) and the load reference.
octane_add_test(multibody_rover_system_test SOURCES rover_system_test.cpp LIBS octane_rover)
octane_add_test(multibody_wheel_test SOURCES wheel_kinematics_test.cpp LIBS octane_rover)
octane_add_test(multibody_rover_qlpv_test SOURCES rover_qlpv_test.cpp LIBS octane_rover)
octane_add_test(test_rover_load_reference SOURCES load_reference_test.cpp LIBS octane_rover)
