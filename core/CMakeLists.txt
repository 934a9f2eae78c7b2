# octane::core — problem vocabulary: dynamics models, costs, constraints, the optimal control
# problem, references, the controller interface, ODE systems, and the finite-difference checker.
octane_add_library(core SOURCES
  src/constraint.cpp
  src/controller.cpp
  src/cost.cpp
  src/dynamics.cpp
  src/error.cpp
  src/finite_difference.cpp
  src/linear_system.cpp
  src/nlp.cpp
  src/ode.cpp
  src/problem.cpp
  src/qlpv.cpp
  src/reference.cpp
  src/trajectory_reference.cpp
  src/rk4.cpp
  src/unavailable.cpp
)
target_link_libraries(octane_core PUBLIC Eigen3::Eigen)
if(OCTANE_NATIVE_ARCH)
  # PUBLIC: every target linking octane sees the same Eigen vector width (alignment and ABI of
  # fixed-size Eigen types must agree across translation units).
  target_compile_options(octane_core PUBLIC -march=native)
endif()
