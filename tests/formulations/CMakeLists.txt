add_subdirectory(lqr)
