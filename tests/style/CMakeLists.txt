# Habits of the tree, checked like any other test: every C++ file formatted as .clang-format says,
# and the include graph within docs/architecture.md's layers and roles (no include from a lower
# layer to a higher one, no harness file including a batch or records header, no third-party
# adapter including another), and header paths that name their folder.
add_test(NAME style_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(style_format PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS style)
if(EXISTS /usr/bin/python3)
  add_test(NAME style_layers
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(style_layers PROPERTIES TIMEOUT 60 LABELS style)
  add_test(NAME style_layers_finds_violations
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_test.py)
  set_tests_properties(style_layers_finds_violations PROPERTIES TIMEOUT 60 LABELS style)
endif()
