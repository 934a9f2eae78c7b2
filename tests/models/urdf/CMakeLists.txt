# Robots from their URDF: the loader (against the rover's arm, errors) and MuJoCo loading the same
# files as the independent engine.
octane_add_test(urdf_robot_test SOURCES urdf_robot_test.cpp LIBS octane_urdf octane_models)
octane_add_test(urdf_mujoco_test SOURCES urdf_mujoco_test.cpp LIBS octane_urdf mujoco::mujoco)
foreach(t urdf_robot_test urdf_mujoco_test)
  target_compile_definitions(${t} PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
