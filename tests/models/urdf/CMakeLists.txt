# Robots from their URDF: the loader (against the rover's arm, errors), MuJoCo loading the same
# files as the independent engine, and the arm point-to-point experiment (shortened).
octane_add_test(urdf_robot_test SOURCES urdf_robot_test.cpp LIBS octane_urdf octane_models octane_rover)
octane_add_test(urdf_mujoco_test SOURCES urdf_mujoco_test.cpp LIBS octane_urdf mujoco::mujoco)
octane_add_test(urdf_experiment_test SOURCES urdf_experiment_test.cpp LIBS octane_experiments)
foreach(t urdf_robot_test urdf_mujoco_test urdf_experiment_test)
  target_compile_definitions(${t} PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_include_directories(urdf_experiment_test PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/experiments)
