# Rigid-body algorithms and the rover system. MuJoCo serves as the independent reference engine.
octane_add_test(multibody_mujoco_test SOURCES mujoco_comparison_test.cpp
  LIBS octane_models mujoco::mujoco)
