octane_add_sources(octane_models SOURCES
  src/double_integrator.cpp
  src/cart_pole.cpp
)
