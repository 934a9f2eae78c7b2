// End-to-end tests of plug-ins in the `octane` program: `types --plugin`, a file's `plugins`
// (relative to its folder), file:line:key errors of a plug-in's keys, clashes with built-in
// types and between plug-ins, and the provenance of runs and sweep points (the plug-in's SHA-256
// in metadata.json, sweep.json and the point ids).

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "config_files.hpp"
#include "run_octane.hpp"
#include "octane/experiments/harness/files.hpp"

namespace {

namespace fs = std::filesystem;
using octane::experiments::sha256File;
using octane::experiments::test::q;
using octane::experiments::test::readFile;
using octane::experiments::test::Result;
using octane::experiments::test::runOctane;
using octane::experiments::test::TempDir;

/// The oscillator of the test plug-in under the plug-in's controller and the built-in LQR.
const char* kOscillator = R"(plugins = ["lib/libtest_plugin.so"]

[experiment]
name = "osc"
duration = 0.2
dt = 0.02
x0 = [1.0, 0.0]

[model]
type = "test_oscillator"
stiffness = 2.0

[reference]
type = "constant"

[[controllers]]
type = "test_hold"
name = "Hold"

[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [1.0, 1.0]
r = [1.0]
)";

/// The folder with lib/libtest_plugin.so (a copy of `plugin`) and osc.toml.
fs::path setUp(const TempDir& dir, const std::string& text = kOscillator,
               const fs::path& plugin = TEST_PLUGIN) {
  fs::create_directories(dir.path() / "lib");
  fs::copy_file(plugin, dir.path() / "lib" / "libtest_plugin.so",
                fs::copy_options::overwrite_existing);
  return dir.write("osc.toml", text);
}

std::set<std::string> pointIds(const fs::path& sweep) {
  std::set<std::string> ids;
  const nlohmann::json manifest = nlohmann::json::parse(readFile(sweep / "sweep.json"));
  for (const auto& p : manifest["points"]) {
    ids.insert(p["id"].get<std::string>());
  }
  return ids;
}

TEST(OctanePlugins, TypesListsAPluginsTypesAndWhereTheyCameFrom) {
  TempDir dir("plugin_cli");
  const Result r = runOctane(dir, std::string("types --plugin ") + q(TEST_PLUGIN));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string canonical = fs::canonical(TEST_PLUGIN).string();
  EXPECT_NE(r.out.find("  test_oscillator   (from plug-in " + canonical + ")\n      stiffness"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  test_hold   (from plug-in " + canonical + ")"), std::string::npos);
  EXPECT_NE(r.out.find("  cart_pole\n"), std::string::npos) << "built-ins have no origin";
  EXPECT_NE(r.out.find("plug-ins:\n  " + canonical), std::string::npos) << r.out;
}

TEST(OctanePlugins, RunLoadsTheFilesPluginsAndRecordsTheirSha256) {
  TempDir dir("plugin_cli");
  const auto config = setUp(dir);
  const Result r = runOctane(dir, "run " + q(config) + " --quiet -o " + q(dir.path() / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| Hold "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| LQR "), std::string::npos) << r.out;
  const auto meta = nlohmann::json::parse(readFile(dir.path() / "out/osc/Hold/metadata.json"));
  const auto plugin = fs::canonical(dir.path() / "lib/libtest_plugin.so");
  const nlohmann::json& env = meta.contains("environment") ? meta["environment"] : meta;
  ASSERT_TRUE(env.contains("plugins")) << meta.dump(2);
  ASSERT_EQ(env["plugins"].size(), 1u);
  EXPECT_EQ(env["plugins"][0]["name"], "test_plugin");
  EXPECT_EQ(env["plugins"][0]["path"], plugin.string());
  EXPECT_EQ(env["plugins"][0]["sha256"], sha256File(plugin));
  EXPECT_EQ(env["program"]["sha256"], sha256File(OCTANE_CLI));
}

TEST(OctanePlugins, APluginTypesBadKeysGiveFileLineKey) {
  TempDir dir("plugin_cli");
  std::string text = kOscillator;
  text.replace(text.find("stiffness = 2.0"), 15, "stiffnes = 2.0");
  Result r = runOctane(dir, "run " + q(setUp(dir, text)) + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("osc.toml:11: unknown key 'model.stiffnes' (expected one of: type, "
                       "stiffness"),
            std::string::npos)
      << r.err;
  text = kOscillator;
  text.replace(text.find("stiffness = 2.0"), 15, "stiffness = -2.0");
  r = runOctane(dir, "run " + q(setUp(dir, text)) + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("osc.toml:11: key 'model.stiffness': expected a positive number"),
            std::string::npos)
      << r.err;
}

TEST(OctanePlugins, BadPluginsAreErrorsNamingThePlugin) {
  TempDir dir("plugin_cli");
  // A missing file named by the file: resolved against the file's folder.
  std::string text = kOscillator;
  text.replace(text.find("lib/libtest_plugin.so"), 21, "lib/libmissing.so");
  Result r = runOctane(dir, "run " + q(setUp(dir, text)) + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("octane: error: plug-in '" + (dir.path() / "lib/libmissing.so").string() +
                       "': cannot be loaded: "),
            std::string::npos)
      << r.err;
  // `plugins` of the wrong type.
  text = kOscillator;
  text.replace(0, text.find('\n'), "plugins = \"lib/libtest_plugin.so\"");
  r = runOctane(dir, "run " + q(setUp(dir, text)) + " --quiet");
  EXPECT_NE(r.err.find("osc.toml:1: key 'plugins': expected an array"), std::string::npos) << r.err;
  // No entry point, and another ABI.
  r = runOctane(dir, std::string("types --plugin ") + q(TEST_PLUGIN_NO_ENTRY));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("libtest_plugin_no_entry.so': not an octane plug-in: no entry point"),
            std::string::npos)
      << r.err;
  r = runOctane(dir, std::string("types --plugin ") + q(TEST_PLUGIN_WRONG_ABI));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("built for another octane or ABI: Eigen alignment"), std::string::npos)
      << r.err;
}

TEST(OctanePlugins, ATypeThatClashesNamesBothOrigins) {
  TempDir dir("plugin_cli");
  Result r = runOctane(dir, std::string("types --plugin ") + q(TEST_PLUGIN_BUILTIN_CLASH));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(fs::canonical(TEST_PLUGIN_BUILTIN_CLASH).string() +
                       "': experiment registry: model type 'cart_pole' is already registered "
                       "by the program (a built-in type)"),
            std::string::npos)
      << r.err;
  r = runOctane(
      dir, std::string("types --plugin ") + q(TEST_PLUGIN) + " --plugin " + q(TEST_PLUGIN_VARIANT));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("libtest_plugin_variant.so': experiment registry: model type "
                       "'test_oscillator' is already registered by plug-in " +
                       fs::canonical(TEST_PLUGIN).string()),
            std::string::npos)
      << r.err;
  // The same plug-in twice (the file's and --plugin) is loaded once.
  const auto config = setUp(dir);
  r = runOctane(dir, "run " + q(config) + " --quiet --plugin " +
                         q(dir.path() / "lib/../lib/libtest_plugin.so") + " -o " +
                         q(dir.path() / "out"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(OctanePlugins, ARebuiltPluginGivesNewSweepPointsAnUnchangedOneResumes) {
  TempDir dir("plugin_cli");
  const auto config = setUp(dir);
  const std::string sweep = "sweep " + q(config) +
                            " --set model.stiffness=1.0,3.0 --jobs 2 --quiet -o " +
                            q(dir.path() / "sweep");
  Result r = runOctane(dir, sweep);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 complete, 0 failed, 0 pending; 2 ran here"), std::string::npos) << r.out;
  const auto first = pointIds(dir.path() / "sweep");
  const auto manifest = nlohmann::json::parse(readFile(dir.path() / "sweep/sweep.json"));
  EXPECT_EQ(manifest["plugins"][0]["sha256"], sha256File(TEST_PLUGIN)) << manifest.dump(2);
  const std::string id = *first.begin();
  const auto point =
      nlohmann::json::parse(readFile(dir.path() / "sweep/points" / id / "point.json"));
  EXPECT_EQ(point["plugins"][0]["sha256"], sha256File(TEST_PLUGIN)) << point.dump(2);
  // The point's config names the plug-in by its absolute path (the worker loads it from there).
  EXPECT_NE(readFile(dir.path() / "sweep/points" / id / "config.toml")
                .find((dir.path() / "lib/libtest_plugin.so").string()),
            std::string::npos);

  r = runOctane(dir, sweep);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("ran here"), std::string::npos) << "resumed: nothing ran\n" << r.out;
  EXPECT_EQ(pointIds(dir.path() / "sweep"), first);

  // The same types, another build: other points, which the old folder does not hold.
  setUp(dir, kOscillator, TEST_PLUGIN_VARIANT);
  r = runOctane(dir, sweep);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds a different sweep"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("another build of octane or of a plug-in"), std::string::npos) << r.err;
  r = runOctane(dir, "sweep " + q(config) + " --set model.stiffness=1.0,3.0 --jobs 2 --quiet -o " +
                         q(dir.path() / "rebuilt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 complete, 0 failed, 0 pending; 2 ran here"), std::string::npos) << r.out;
  for (const auto& i : pointIds(dir.path() / "rebuilt")) {
    EXPECT_EQ(first.count(i), 0u) << "new ids for a new build";
  }
}

TEST(OctanePlugins, ReplayLoadsThePluginsOfTheDumpedExperimentFromAnywhere) {
  TempDir dir("plugin_cli");
  std::string text = kOscillator;
  text += R"(
[dump]
samples = [1]

[[controllers]]
type = "dms"
name = "DMS"
horizon = 5
[controllers.weights]
q = [1.0, 1.0]
r = [1.0]
)";
  const auto config = setUp(dir, text);
  Result r = runOctane(dir, "run " + q(config) + " --quiet -o " + q(dir.path() / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto dump = dir.path() / "out/osc/DMS/dumps/sample_1.json";
  ASSERT_TRUE(fs::exists(dump)) << r.out;
  // The dump embeds the file with the plug-in's absolute path; replay from another folder.
  r = runOctane(dir, "replay " + q(dump));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("NLP of controller 'DMS', sample 1"), std::string::npos) << r.out;
}

}  // namespace
