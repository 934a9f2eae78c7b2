add_subdirectory(lqr)
add_subdirectory(allocation)
add_subdirectory(stage1)
add_subdirectory(multiple_shooting)
