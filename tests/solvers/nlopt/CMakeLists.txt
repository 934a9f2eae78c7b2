octane_add_test(test_solvers_nlopt SOURCES nlopt_solver_test.cpp LIBS octane_nlopt octane_ipopt)
# A build without NLopt: octane::nlopt is its stub, and a program linked against it is told that
# NLopt is not available in this build (configures the project afresh in the build tree and
# builds octane::core and octane::nlopt there: about a minute on two cores).
add_test(NAME nlopt_unavailable_build
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_without_nlopt.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/without_nlopt ${CMAKE_CXX_COMPILER})
set_tests_properties(nlopt_unavailable_build PROPERTIES TIMEOUT 900 LABELS optional)
