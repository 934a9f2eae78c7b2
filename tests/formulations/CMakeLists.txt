add_subdirectory(lqr)
add_subdirectory(allocation)
add_subdirectory(stage1)
