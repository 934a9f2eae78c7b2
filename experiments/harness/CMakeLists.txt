octane_add_sources(octane_experiments SOURCES
  src/metrics.cpp
)
