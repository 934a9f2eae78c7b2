#include "octane/experiments/harness/plugin_loader.hpp"

#include <gtest/gtest.h>

#include <string>

#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/version.hpp"

namespace octane::experiments {
namespace {

using test::TempDir;

std::string loadError(const std::string& path) {
  ExperimentRegistry registry;
  try {
    loadPlugin(path, registry);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error loading " << path;
  return "";
}

TEST(PluginAbi, ProgramStampNamesTheVersionAndTheAbi) {
  const std::string abi = programPluginAbi();
  EXPECT_NE(abi.find(std::string("octane=") + OCTANE_VERSION_STRING), std::string::npos) << abi;
  for (const char* key : {"gxx_abi=", "cxx11_abi=", "eigen=", "eigen_max_align_bytes=",
                          "eigen_max_static_align_bytes=", "eigen_simd="}) {
    EXPECT_NE(abi.find(key), std::string::npos) << key << " in " << abi;
  }
  EXPECT_EQ(pluginAbiMismatch(abi, abi), "");
}

TEST(PluginAbi, MismatchNamesEveryFieldThatDiffersButNotTheName) {
  const std::string program = "octane-plugin-abi=1;octane=0.1.0;cxx11_abi=1;eigen=3.4.0;name=";
  EXPECT_EQ(pluginAbiMismatch(program, program + "other"), "");
  const std::string m =
      pluginAbiMismatch(program, "octane-plugin-abi=1;octane=0.2.0;cxx11_abi=0;eigen=3.4.0;name=x");
  EXPECT_NE(m.find("octane version 0.2.0 (the program: 0.1.0)"), std::string::npos) << m;
  EXPECT_NE(m.find("_GLIBCXX_USE_CXX11_ABI) 0 (the program: 1)"), std::string::npos) << m;
  EXPECT_EQ(m.find("Eigen version"), std::string::npos) << m;
  const std::string missing = pluginAbiMismatch(program, "octane=0.1.0");
  EXPECT_NE(missing.find("(_GLIBCXX_USE_CXX11_ABI) (none) (the program: 1)"), std::string::npos)
      << missing;
}

TEST(PluginLoader, MissingFileIsAnErrorWithDlopensWords) {
  const std::string m = loadError("/nonexistent/libnothing.so");
  EXPECT_NE(m.find("plug-in '/nonexistent/libnothing.so': cannot be loaded: "), std::string::npos)
      << m;
  EXPECT_NE(m.find("No such file"), std::string::npos) << m;
}

TEST(PluginLoader, FileThatIsNoSharedLibraryIsRefused) {
  TempDir dir("plugin");
  const auto path = dir.write("libtext.so", "not an ELF file\n");
  const std::string m = loadError(path.string());
  EXPECT_NE(m.find("not a shared library"), std::string::npos) << m;
}

TEST(PluginLoader, LibraryWithoutEntryPointIsRefused) {
  const std::string m = loadError(TEST_PLUGIN_NO_ENTRY);
  EXPECT_NE(m.find("not an octane plug-in: no entry point octane_plugin_register"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("undefined symbol: octane_plugin_register"), std::string::npos) << m;  // dlerror
}

TEST(PluginLoader, WrongAbiStampIsRefusedBeforeLoading) {
  const std::string m = loadError(TEST_PLUGIN_WRONG_ABI);
  EXPECT_NE(m.find("libtest_plugin_wrong_abi.so': built for another octane or ABI"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("Eigen alignment (EIGEN_MAX_ALIGN_BYTES) 64 (the program: "), std::string::npos)
      << m;
}

TEST(PluginLoader, ProgramThatDoesNotExportOctaneSaysHowToBuildIt) {
  // This test program links octane without octane_enable_plugins: the plug-in's octane symbols
  // have nothing to resolve to.
  const std::string m = loadError(TEST_PLUGIN);
  EXPECT_NE(m.find("cannot be loaded: "), std::string::npos) << m;
  EXPECT_NE(m.find("undefined symbol"), std::string::npos) << m;
  EXPECT_NE(m.find("octane_enable_plugins"), std::string::npos) << m;
}

TEST(PluginPaths, RelativeToTheFilesFolderAndCheckedWithFileLineKey) {
  TempDir dir("plugin");
  const auto file = dir.write("e.toml", "plugins = [\"lib/libq.so\", \"/abs/libr.so\"]\n");
  const auto paths = pluginPaths(file);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0], dir.path() / "lib" / "libq.so");
  EXPECT_EQ(paths[1], "/abs/libr.so");
  EXPECT_TRUE(pluginPaths(dir.write("none.toml", "[experiment]\nname = \"x\"\n")).empty());
  try {
    pluginPaths(dir.write("bad.toml", "\nplugins = \"libq.so\"\n"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2: key 'plugins': expected an array"),
              std::string::npos)
        << e.what();
  }
  TomlValue root = parseTomlText("plugins = [\"a.so\"]\n", "x.toml");
  setPluginPaths(root, {"/p/b.so"});
  EXPECT_EQ(pluginPaths(root, "/elsewhere/x.toml").at(0), "/p/b.so");
  setPluginPaths(root, {});
  EXPECT_TRUE(pluginPaths(root, "/elsewhere/x.toml").empty());
}

TEST(Provenance, IsTheRevisionAloneWithoutPlugins) {
  ASSERT_TRUE(loadedPlugins().empty());
  EXPECT_EQ(provenance("abc123"), "abc123");
  EXPECT_EQ(provenance("abc123", true), "abc123\nprogram " + programSha256());
  EXPECT_EQ(programSha256(), sha256File("/proc/self/exe"));
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

}  // namespace
}  // namespace octane::experiments
