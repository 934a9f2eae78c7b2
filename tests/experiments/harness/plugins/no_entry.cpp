// A shared library that is not an octane plug-in: no OCTANE_PLUGIN entry point.
extern "C" int test_not_a_plugin() { return 42; }
