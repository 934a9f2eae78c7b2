# Plug-ins for the loader's tests, built the way a user builds one (octane_add_plugin):
#   test_plugin                 the oscillator model and the test_hold controller
#   test_plugin_variant         the same types, other bytes (a rebuilt plug-in: new SHA-256)
#   test_plugin_builtin_clash   also registers the built-in model type cart_pole
#   test_plugin_wrong_abi       built with another Eigen alignment: refused by its ABI stamp
#   test_plugin_no_entry        a shared library without OCTANE_PLUGIN
octane_add_plugin(test_plugin SOURCES test_plugin.cpp)
octane_add_plugin(test_plugin_variant SOURCES test_plugin.cpp)
target_compile_definitions(test_plugin_variant PRIVATE TEST_PLUGIN_VARIANT)
octane_add_plugin(test_plugin_builtin_clash SOURCES test_plugin.cpp)
target_compile_definitions(test_plugin_builtin_clash PRIVATE TEST_PLUGIN_BUILTIN_CLASH)
octane_add_plugin(test_plugin_wrong_abi SOURCES test_plugin.cpp)
target_compile_definitions(test_plugin_wrong_abi PRIVATE EIGEN_MAX_ALIGN_BYTES=64)
add_library(test_plugin_no_entry MODULE no_entry.cpp)
foreach(plugin test_plugin test_plugin_variant test_plugin_builtin_clash test_plugin_wrong_abi
        test_plugin_no_entry)
  octane_set_warnings(${plugin})
endforeach()
set(OCTANE_TEST_PLUGINS test_plugin test_plugin_variant test_plugin_builtin_clash
    test_plugin_wrong_abi test_plugin_no_entry PARENT_SCOPE)
