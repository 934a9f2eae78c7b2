# The records of runs: problem dumps ([dump], written while a run goes, as a run attachment) and
# their replay by `octane replay` (docs/reliability.md).
octane_add_library(records SOURCES
  src/dump.cpp
  src/dump_attachment.cpp
  src/replay.cpp
)
target_link_libraries(octane_records PUBLIC octane_harness octane_solvers
                      PRIVATE octane_ipopt octane_nlopt octane_sparse)
