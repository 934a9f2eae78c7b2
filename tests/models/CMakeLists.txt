add_subdirectory(simple)
add_subdirectory(multibody)
add_subdirectory(validation)
add_subdirectory(urdf)
