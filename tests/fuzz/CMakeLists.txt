# Fuzz targets (docs/reliability.md). The default build compiles each LLVMFuzzerTestOneInput with
# the project's compiler against corpus_driver.cpp, a main that feeds every seed of the target's
# corpus and fixed mutations of it: a short deterministic pass that runs with the suite. The
# libFuzzer binaries are built and run by `make fuzz` (scripts/fuzz.sh: clang, libFuzzer and
# the sanitizers over the same target files).
set(OCTANE_FUZZ_TARGETS experiment_loader replay_reader sweep_expansion)
foreach(target IN LISTS OCTANE_FUZZ_TARGETS)
  add_executable(fuzz_${target}_corpus fuzz_${target}.cpp corpus_driver.cpp)
  target_link_libraries(fuzz_${target}_corpus PRIVATE octane_experiments)
  octane_set_warnings(fuzz_${target}_corpus)
  add_test(NAME fuzz_${target}_corpus
    COMMAND fuzz_${target}_corpus --mutations=16 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_${target}_corpus PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()
