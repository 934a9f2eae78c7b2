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
  src/reference.cpp
  src/rk4.cpp
)
target_link_libraries(octane_core PUBLIC Eigen3::Eigen)
