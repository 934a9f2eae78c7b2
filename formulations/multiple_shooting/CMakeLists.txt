# Direct multiple shooting (octane/formulations/multiple_shooting/): the transcription OCP -> NLP
# (multiple_shooting_nlp; its bounds and sparsity patterns in multiple_shooting_pattern, its
# Hessian in multiple_shooting_hessian), mesh continuation between two grids (mesh_continuation) and the
# nonlinear MPC controller on any NlpSolver (multiple_shooting_controller).
octane_add_sources(octane_formulations SOURCES
  src/multiple_shooting_nlp.cpp
  src/multiple_shooting_pattern.cpp
  src/multiple_shooting_hessian.cpp
  src/mesh_continuation.cpp
  src/multiple_shooting_controller.cpp
)
# The intervals of one evaluation are integrated on MultipleShootingSettings::threads threads.
target_link_libraries(octane_formulations PRIVATE OpenMP::OpenMP_CXX)
