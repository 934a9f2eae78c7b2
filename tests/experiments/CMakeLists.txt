# Tests of experiments/, one folder per role as in the source tree; config_files.hpp is their
# shared helper (temporary experiment files).
add_subdirectory(harness)
add_subdirectory(records)
add_subdirectory(builtin)
add_subdirectory(batch)
add_subdirectory(cli)
add_subdirectory(rover)
