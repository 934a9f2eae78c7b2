# Many runs of one experiment file: sweeps (grids over any key, content-addressed points), their
# resumable parallel runner, shards and Slurm job arrays, and the merged tables.
octane_add_library(batch SOURCES
  src/sweep.cpp
  src/sweep_folder.cpp
  src/sweep_runner.cpp
  src/sweep_merge.cpp
  src/slurm.cpp
)
# Content hashes of sweep points: the harness's SHA-256 (files.hpp).
target_link_libraries(octane_batch PUBLIC octane_harness)
