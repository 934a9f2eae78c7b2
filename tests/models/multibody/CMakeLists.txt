# Rigid-body algorithms. MuJoCo serves as the independent reference engine; the rover's arm trees
# (experiments/rover) are the realistic test trees.
octane_add_test(multibody_mujoco_test SOURCES mujoco_comparison_test.cpp
  LIBS octane_models octane_rover mujoco::mujoco)
octane_add_test(multibody_algorithms_test SOURCES algorithms_test.cpp LIBS octane_models octane_rover)
# The rotation vocabulary of spatial.hpp: exp and log near 0 and pi, Euler angles, autodiff.
octane_add_test(multibody_spatial_test SOURCES spatial_test.cpp LIBS octane_models)
