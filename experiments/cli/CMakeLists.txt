# The `octane` program (target octane_cli, file `octane`; the target name `octane` is the
# umbrella library). `make paper` runs build/experiments/cli/octane.
add_executable(octane_cli main.cpp)
set_target_properties(octane_cli PROPERTIES OUTPUT_NAME octane CXX_EXTENSIONS OFF)
target_link_libraries(octane_cli PRIVATE octane_harness octane_records octane_builtin octane_batch
                      octane_rover CLI11::CLI11)
octane_set_warnings(octane_cli)
# Loads plug-ins (docs/extending.md): every octane library whole-archive, symbols exported.
octane_enable_plugins(octane_cli)
install(TARGETS octane_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
