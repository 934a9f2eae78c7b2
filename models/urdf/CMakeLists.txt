# Robots from their URDF (docs/models.md, "Your own robot from its URDF"): the loader, the one
# adapter of urdfdom (liburdfdom), and the fixed-base model on octane's tree algorithms. Its own
# target octane::urdf; urdfdom and its TinyXML and console_bridge stay behind this folder (PRIVATE,
# included by the .cpp files only). The shipped robot files are installed under
# share/octane/robots, where findRobotFile looks for them.
octane_add_library(urdf SOURCES
  src/urdf_robot.cpp
  src/urdf_model.cpp
)
target_link_libraries(octane_urdf PUBLIC octane_models PRIVATE urdfdom::urdfdom_model)
target_compile_definitions(octane_urdf PRIVATE
  OCTANE_URDF_INSTALLED_ROBOTS="${CMAKE_INSTALL_FULL_DATADIR}/octane/robots"
  OCTANE_URDF_SOURCE_ROBOTS="${CMAKE_CURRENT_SOURCE_DIR}/robots")
install(FILES robots/mini_ssrms.urdf robots/two_link_arm.urdf
  DESTINATION ${CMAKE_INSTALL_DATADIR}/octane/robots)
