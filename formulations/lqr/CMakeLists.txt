octane_add_sources(octane_formulations SOURCES
  src/lqr_controller.cpp
)
