# The plot scripts of scripts/ (Debian's python3-matplotlib; a test is skipped, exit code 77,
# when /usr/bin/python3 lacks it). plot_experiment.py runs on a real experiment of the CLI.
if(EXISTS /usr/bin/python3)
  add_test(NAME plot_experiment_script
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_experiment_test.py
            $<TARGET_FILE:octane_cli> ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties(plot_experiment_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
if(EXISTS /usr/bin/python3)
  add_test(NAME plot_sweep_script
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_sweep_test.py
            ${PROJECT_SOURCE_DIR}/scripts $<TARGET_FILE:octane_cli>)
  set_tests_properties(plot_sweep_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
if(EXISTS /usr/bin/python3)
  add_test(NAME robustness_table_script
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/robustness_table_test.py
            ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties(robustness_table_script PROPERTIES TIMEOUT 60)
endif()
