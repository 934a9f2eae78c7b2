# Rigid-body algorithms and the rover system. MuJoCo serves as the independent reference engine.
octane_add_test(multibody_mujoco_test SOURCES mujoco_comparison_test.cpp
  LIBS octane_models mujoco::mujoco)
octane_add_test(multibody_rover_system_test SOURCES rover_system_test.cpp LIBS octane_models)
octane_add_test(multibody_wheel_test SOURCES wheel_kinematics_test.cpp LIBS octane_models)
octane_add_test(multibody_algorithms_test SOURCES algorithms_test.cpp LIBS octane_models)
octane_add_test(multibody_rover_qlpv_test SOURCES rover_qlpv_test.cpp LIBS octane_models)
