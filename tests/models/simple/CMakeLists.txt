octane_add_test(test_models_simple
  SOURCES
    double_integrator_test.cpp
    cart_pole_test.cpp
  LIBS octane_models)
