# The shared conformance suite. A new case is registered in registry.cpp; link its library here.
octane_add_test(test_conformance
  SOURCES
    registry.cpp
    checks.cpp
    conformance_test.cpp
  LIBS octane_core octane_models)
target_include_directories(test_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
