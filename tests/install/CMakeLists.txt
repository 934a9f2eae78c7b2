# The installed CMake package works for a driver outside the tree (find_package(octane)). The
# driver is compiled with this tree's CXX flags, so it links against a sanitizer build too.
add_test(NAME install.external_driver
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          "${CMAKE_CXX_FLAGS}")
set_tests_properties(install.external_driver PROPERTIES TIMEOUT 600 LABELS install RUN_SERIAL TRUE)
# A plug-in built against the installed package (examples/plugin_quadrotor) and loaded by the
# installed `octane`: run, sweep on 2 workers, resume, new points after a rebuild.
add_test(NAME install.plugin_quadrotor
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_plugin_install_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} "${CMAKE_CXX_FLAGS}")
set_tests_properties(install.plugin_quadrotor PROPERTIES TIMEOUT 600 LABELS install RUN_SERIAL TRUE)
