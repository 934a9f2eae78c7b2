add_subdirectory(lqr)
add_subdirectory(allocation)
