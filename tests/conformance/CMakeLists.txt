# The shared conformance suite. A new model, cost or constraint is registered in registry.cpp, a
# new quasi-LPV realisation in realisation_conformance_test.cpp; link its library here.
octane_add_test(test_conformance
  SOURCES
    registry.cpp
    checks.cpp
    conformance_test.cpp
    realisation_conformance_test.cpp
  LIBS octane_core octane_models octane_urdf octane_rover)
target_include_directories(test_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_conformance PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
