add_subdirectory(simple)
add_subdirectory(multibody)
