// Sweeps: key paths, command-line values, the [sweep] syntax, expansion order, content hashes,
// validation messages (file, line, key) and the CSV reader used by the merge.

#include "octane/experiments/batch/sweep.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "config_files.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/batch/sweep_merge.hpp"
#include "octane/experiments/batch/sweep_runner.hpp"
#include "octane/experiments/harness/files.hpp"

namespace octane::experiments {
namespace {

using test::kSmallConfig;
using test::replaced;
using test::TempDir;

TomlValue parse(const std::string& text) {
  std::istringstream in(text);
  return toml::parse<toml::discard_comments, std::map, std::vector>(in, "test.toml");
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SetConfigValue, SetsNestedKeysCreatesTablesAndPicksArrayElements) {
  TomlValue doc = parse(kSmallConfig);
  setConfigValue(doc, "model.mass", TomlValue(3.5));
  setConfigValue(doc, "controllers[1].settings.horizon", TomlValue(50));
  setConfigValue(doc, "controllers[LQR soft].weights.r",
                 TomlValue(TomlValue::array_type{TomlValue(2.0)}));
  setConfigValue(doc, "plant.rtol", TomlValue(1e-8));  // [plant] is not in the file: created
  EXPECT_EQ(doc.as_table().at("model").as_table().at("mass").as_floating(), 3.5);
  const auto& c = doc.as_table().at("controllers").as_array();
  EXPECT_EQ(c[1].as_table().at("settings").as_table().at("horizon").as_integer(), 50);
  EXPECT_EQ(c[0].as_table().at("weights").as_table().at("r").as_array()[0].as_floating(), 2.0);
  EXPECT_EQ(doc.as_table().at("plant").as_table().at("rtol").as_floating(), 1e-8);
}

TEST(SetConfigValue, NamesTheKeyAndWhatDoesNotFit) {
  TomlValue doc = parse(kSmallConfig);
  EXPECT_NE(
      messageOf([&] {
        setConfigValue(doc, "controllers[7].name", TomlValue("x"));
      }).find("key 'controllers[7].name': index 7 out of range ('controllers' has 2 elements)"),
      std::string::npos);
  const std::string by_name =
      messageOf([&] { setConfigValue(doc, "controllers[MPC].horizon", TomlValue(3)); });
  EXPECT_NE(
      by_name.find("no element of 'controllers' is named \"MPC\" (names: LQR soft, LQR stiff)"),
      std::string::npos)
      << by_name;
  EXPECT_NE(messageOf([&] {
              setConfigValue(doc, "model.mass.x", TomlValue(1));
            }).find("'model.mass' is not a table"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { setConfigValue(doc, "model..mass", TomlValue(1)); }).find("empty part"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              setConfigValue(doc, "experiment[0].dt", TomlValue(1));
            }).find("'experiment' is not an array of tables"),
            std::string::npos);
}

TEST(CommandLineValues, SplitAtTopLevelCommasAndParseAsToml) {
  EXPECT_EQ(splitCommandLineList("1,2,4"), (std::vector<std::string>{"1", "2", "4"}));
  EXPECT_EQ(splitCommandLineList("[1, 2],[3, 4]"), (std::vector<std::string>{"[1, 2]", "[3, 4]"}));
  EXPECT_EQ(splitCommandLineList("\"a,b\",c"), (std::vector<std::string>{"\"a,b\"", "c"}));
  EXPECT_EQ(splitCommandLineList("5"), (std::vector<std::string>{"5"}));
  EXPECT_TRUE(parseCommandLineValue("5").is_integer());
  EXPECT_EQ(parseCommandLineValue("1e-3").as_floating(), 1e-3);
  EXPECT_EQ(parseCommandLineValue("[1.0, 2]").as_array().size(), 2u);
  EXPECT_TRUE(parseCommandLineValue("true").as_boolean());
  EXPECT_EQ(parseCommandLineValue("rti").as_string().str, "rti");  // bare words are strings
  EXPECT_EQ(parseCommandLineValue("\"x y\"").as_string().str, "x y");
}

// Bytes that are no UTF-8 never enter an experiment from the command line: a bare word was
// taken as a string and a point's id (canonical JSON) then failed with an uncaught JSON error
// (found by fuzz_sweep_expansion; tests/fuzz/corpus/sweep_expansion/set_not_utf8).
TEST(CommandLineValues, BytesThatAreNoUtf8AreRefused) {
  EXPECT_NE(messageOf([] { parseCommandLineValue("a\xff\xfe"); }).find("not valid UTF-8"),
            std::string::npos);
  EXPECT_NE(messageOf([] { parseOverride("name \xff=1"); }).find("--set argument: not valid UTF-8"),
            std::string::npos);
  EXPECT_NE(messageOf([] { checkConfigKey("model.m\xc3"); }).find("key is not valid UTF-8"),
            std::string::npos);
  EXPECT_EQ(parseCommandLineValue("caf\xc3\xa9").as_string().str, "caf\xc3\xa9");  // UTF-8
  TempDir dir("sweep_not_utf8");
  const auto file = dir.write("small.toml", std::string(kSmallConfig));
  EXPECT_NE(messageOf([&] { loadSweep(file, {"experiment.name=x\xff"}); }).find("not valid UTF-8"),
            std::string::npos);
}

/// kSmallConfig with a [sweep]: a grid axis, a named zip axis, repetitions.
std::string sweepConfig() {
  return std::string(kSmallConfig) + R"(
[sweep]
repetitions = 2
[[sweep.grid]]
key = "model.mass"
values = [1.0, 2.0, 4.0]
[[sweep.grid]]
name = "weighting"
labels = ["soft", "hard"]
keys = ["controllers[LQR soft].weights.r", "controllers[LQR stiff].weights.r"]
values = [[[1.0], [0.1]], [[10.0], [1.0]]]
[[sweep.pivot]]
metric = "e_norm_rms"
rows = "model.mass"
columns = "weighting"
controller = "LQR soft"
)";
}

TEST(Sweep, ExpandsTheGridLastAxisFastestRepetitionsFastestOfAll) {
  TempDir dir("sweep");
  const auto file = dir.write("s.toml", sweepConfig());
  const SweepSpec spec = loadSweep(file, {});
  EXPECT_EQ(spec.parameters(), (std::vector<std::string>{"model.mass", "weighting", "repetition"}));
  EXPECT_EQ(spec.size(), 12u);
  EXPECT_EQ(spec.base.as_table().count("sweep"), 0u);
  const auto points = expandSweep(spec, "rev");
  ASSERT_EQ(points.size(), 12u);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    EXPECT_EQ(p.index, i);
    ids.insert(p.id);
    EXPECT_EQ(p.repetition, static_cast<int>(i % 2));
    EXPECT_EQ(p.parameters["repetition"], static_cast<int>(i % 2));
    const double mass = std::vector<double>{1.0, 2.0, 4.0}[i / 4];
    EXPECT_EQ(p.parameters["model.mass"].get<double>(), mass);
    EXPECT_EQ(p.parameters["weighting"], (i / 2) % 2 == 0 ? "soft" : "hard");
    const auto& t = p.config.as_table();
    EXPECT_EQ(t.at("model").as_table().at("mass").as_floating(), mass);
    const double r_stiff = (i / 2) % 2 == 0 ? 0.1 : 1.0;
    EXPECT_EQ(t.at("controllers")
                  .as_array()[1]
                  .as_table()
                  .at("weights")
                  .as_table()
                  .at("r")
                  .as_array()[0]
                  .as_floating(),
              r_stiff);
    // The key order of a point's parameters is the sweep order.
    EXPECT_EQ(p.parameters.begin().key(), "model.mass");
  }
  EXPECT_EQ(ids.size(), 12u) << "every point has its own id";
  EXPECT_NO_THROW(validateSweep(spec, builtinRegistry()));
}

TEST(Sweep, ExplicitPointsAndCommandLineAxes) {
  TempDir dir("sweep");
  const auto file = dir.write("s.toml", std::string(kSmallConfig) + R"(
[sweep]
[[sweep.grid]]
points = [{ "model.mass" = 1.0, "experiment.x0" = [1.0, 0.0] }, { "model.mass" = 3.0 }]
)");
  const SweepSpec spec = loadSweep(
      file, {"experiment.duration=0.5", "controllers[0].weights.q=[1.0, 0.1],[5.0, 0.5]"});
  EXPECT_EQ(spec.parameters(),
            (std::vector<std::string>{"experiment.x0", "model.mass", "controllers[0].weights.q"}));
  const auto points = expandSweep(spec, "rev");
  ASSERT_EQ(points.size(), 4u);
  EXPECT_TRUE(points[2].parameters["experiment.x0"].is_null())
      << "the second point does not set x0";
  EXPECT_EQ(points[3].parameters["model.mass"].get<double>(), 3.0);
  EXPECT_EQ(points[1].parameters["controllers[0].weights.q"].dump(), "[5.0,0.5]");
  for (const auto& p : points) {
    EXPECT_EQ(p.config.as_table().at("experiment").as_table().at("duration").as_floating(), 0.5);
  }
  EXPECT_NO_THROW(validateSweep(spec, builtinRegistry()));

  // --set on a key the file sweeps replaces that axis; a single value removes it.
  const auto grid = dir.write("g.toml", std::string(kSmallConfig) + R"(
[sweep]
[[sweep.grid]]
key = "model.mass"
values = [1.0, 2.0, 4.0]
)");
  EXPECT_EQ(loadSweep(grid, {"model.mass=5,6"}).size(), 2u);
  const SweepSpec one = loadSweep(grid, {"model.mass=5"});
  EXPECT_EQ(one.size(), 1u);
  EXPECT_EQ(one.base.as_table().at("model").as_table().at("mass").as_integer(), 5);
}

TEST(Sweep, PointIdsAreContentHashes) {
  TomlValue a = parse(kSmallConfig);
  const std::string id = pointId(a, 0, "abc");
  EXPECT_EQ(id.size(), 16u);
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(pointId(parse(kSmallConfig), 0, "abc"), id) << "deterministic";
  EXPECT_NE(pointId(a, 1, "abc"), id) << "the repetition enters the hash";
  EXPECT_NE(pointId(a, 0, "abd"), id) << "the build revision enters the hash";
  TomlValue b = a;
  setConfigValue(b, "model.mass", TomlValue(2.0000000000000004));
  EXPECT_NE(pointId(b, 0, "abc"), id) << "any value, to the last bit";
  TomlValue c = a;
  setConfigValue(c, "experiment.output", TomlValue("elsewhere"));
  EXPECT_EQ(pointId(c, 0, "abc"), id) << "the output folder is not part of the point";
  // Formatting a point and reading it back gives the same point (config.toml round-trips).
  setConfigValue(b, "plant.rtol", TomlValue(1.0 / 3.0));
  EXPECT_EQ(pointId(parse(formatToml(b)), 0, "abc"), pointId(b, 0, "abc"));
}

TEST(SweepSharing, ARunIsTheExperimentWithoutTheOtherControllersAndTheTable) {
  const TomlValue a = parse(kSmallConfig);
  const std::string soft = runId(a, 0, 0, "abc");
  const std::string stiff = runId(a, 1, 0, "abc");
  EXPECT_EQ(soft.size(), 16u);
  EXPECT_NE(soft, stiff);
  EXPECT_EQ(runId(a, 2, 0, "abc"), "") << "no third controller";
  // The other controller, [table] and the output folder do not change a run...
  TomlValue b = a;
  setConfigValue(b, "controllers[LQR stiff].settings.horizon", TomlValue(50));
  setConfigValue(b, "table.columns", TomlValue(TomlValue::array_type{TomlValue("e_norm_rms")}));
  setConfigValue(b, "experiment.output", TomlValue("elsewhere"));
  EXPECT_EQ(runId(b, 0, 0, "abc"), soft);
  EXPECT_NE(runId(b, 1, 0, "abc"), stiff);
  // ...everything else does: the model, the plant, [dump], the repetition, the build.
  for (const char* key : {"model.mass", "plant.rtol", "experiment.duration", "dump.every"}) {
    TomlValue c = a;
    setConfigValue(c, key, TomlValue(3));
    EXPECT_NE(runId(c, 0, 0, "abc"), soft) << key;
  }
  EXPECT_NE(runId(a, 0, 1, "abc"), soft);
  EXPECT_NE(runId(a, 0, 0, "abd"), soft);
  // Its place among the controllers does not count: --only keeps the run.
  TomlValue only = a;
  selectControllers(only, {"LQR stiff"});
  EXPECT_EQ(runId(only, 0, 0, "abc"), stiff);
  EXPECT_EQ(messageOf([&] { selectControllers(only, {"LQR soft"}); }),
            "--only LQR soft: no controller of that name (controllers: LQR stiff)");
}

TEST(SweepSharing, EachRunIsOwnedByTheFirstPointThatHasIt) {
  TempDir dir("sweep");
  const auto file = dir.write("s.toml", std::string(kSmallConfig) + R"(
[sweep]
[[sweep.grid]]
key = "controllers[LQR stiff].settings.horizon"
values = [50, 100, 200]
[[sweep.grid]]
key = "controllers[LQR soft].weights.r"
values = [[1.0], [0.5]]
)");
  const auto points = expandSweep(loadSweep(file, {}), "rev");
  ASSERT_EQ(points.size(), 6u);
  std::set<std::string> runs;
  for (const auto& p : points) {
    ASSERT_EQ(p.runs.size(), 2u);
    EXPECT_EQ(p.runs[0].controller, "LQR soft");
    EXPECT_EQ(p.runs[1].controller, "LQR stiff");
    for (const auto& r : p.runs) runs.insert(r.id);
    EXPECT_EQ(p.sweep_id, p.id) << "no --only";
  }
  EXPECT_EQ(runs.size(), 5u) << "3 horizons of LQR stiff, 2 weights of LQR soft";
  // Points (h, r): 0 (50, 1), 1 (50, 0.5), 2 (100, 1), ...: LQR soft's runs are those of points
  // 0 and 1, LQR stiff's those of points 0, 2 and 4.
  const std::vector<std::size_t> soft = {0, 1, 0, 1, 0, 1};
  const std::vector<std::size_t> stiff = {0, 0, 2, 2, 4, 4};
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].runs[0].owner, soft[i]) << i;
    EXPECT_EQ(points[i].runs[1].owner, stiff[i]) << i;
  }
  // --only: fewer controllers, other point ids, the same runs.
  SweepSpec only = loadSweep(file, {});
  only.only = {"LQR soft"};
  const auto fewer = expandSweep(only, "rev");
  ASSERT_EQ(fewer.size(), 6u);
  ASSERT_EQ(fewer[3].runs.size(), 1u);
  EXPECT_EQ(fewer[3].runs[0].id, points[3].runs[0].id);
  EXPECT_NE(fewer[3].id, points[3].id);
  EXPECT_EQ(fewer[3].sweep_id, points[3].id);
  EXPECT_NO_THROW(validateSweep(only, builtinRegistry()));
  only.only = {"LQR firm"};
  EXPECT_EQ(messageOf([&] { validateSweep(only, builtinRegistry()); }),
            "--only LQR firm: no controller of that name (controllers: LQR soft, LQR stiff)");
}

TEST(SweepSharing, ZipAxesFromTheCommandLine) {
  TempDir dir("sweep");
  const auto file = dir.write("z.toml", kSmallConfig);
  SweepSpec spec = loadSweep(file, {"experiment.duration=0.5"});
  addZipAxis(spec, "model.mass,experiment.x0=1.5:[1.0, 0.0],3:[0.0, 1.0]");
  EXPECT_EQ(spec.parameters(), (std::vector<std::string>{"model.mass", "experiment.x0"}));
  const auto points = expandSweep(spec, "rev");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].parameters["model.mass"].get<double>(), 1.5);
  EXPECT_EQ(points[1].parameters["model.mass"].get<int>(), 3);
  EXPECT_EQ(points[1].parameters["experiment.x0"].dump(), "[0.0,1.0]");
  EXPECT_EQ(spec.zip_arguments.size(), 1u);
  EXPECT_NO_THROW(validateSweep(spec, builtinRegistry()));
  // Strings, with ':' inside quotes.
  SweepSpec words = loadSweep(file, {});
  addZipAxis(words, "experiment.name,controllers[0].name=a:\"x:y\",b:z");
  EXPECT_EQ(expandSweep(words, "rev")[0].parameters["controllers[0].name"], "x:y");
  EXPECT_EQ(messageOf([&] { addZipAxis(spec, "model.mass,plant.rtol=1:2,3"); }),
            "--zip model.mass,plant.rtol=1:2,3: value '3': expected 2 values separated by ':', "
            "one per key, got 1");
  EXPECT_EQ(
      messageOf([&] { addZipAxis(spec, "model.mass=1,2"); }),
      "--zip model.mass=1,2: expected two or more keys (one key: --set model.mass=V1,V2,...)");
  EXPECT_EQ(messageOf([&] { addZipAxis(spec, "model.mass"); })
                .rfind("--zip model.mass: expected "
                       "KEY1,KEY2,...=",
                       0),
            0u);
  SweepSpec twice = loadSweep(file, {"model.mass=1,2"});
  EXPECT_NE(messageOf([&] {
              addZipAxis(twice, "model.mass,plant.rtol=1:2");
            }).find("sweep key 'model.mass' is swept twice"),
            std::string::npos);
}

TEST(SweepSharing, PivotsFromTheCommandLine) {
  const SweepPivot p = parsePivot("e_norm_rms:controllers[a:b].horizon:model.mass@LQR stiff");
  EXPECT_EQ(p.metric, "e_norm_rms");
  EXPECT_EQ(p.rows, "controllers[a:b].horizon");
  EXPECT_EQ(p.columns, "model.mass");
  EXPECT_EQ(p.controller, "LQR stiff");
  EXPECT_EQ(parsePivot("m:r:c").controller, "");
  EXPECT_EQ(messageOf([] { parsePivot("m:r"); }),
            "--pivot m:r: expected METRIC:ROWS:COLUMNS or METRIC:ROWS:COLUMNS@CONTROLLER (a metric "
            "key and two swept parameters)");
  EXPECT_EQ(messageOf([] { parsePivot("m:r:c@"); }),
            "--pivot m:r:c@: expected a controller name after '@'");
  TempDir dir("sweep");
  const auto file = dir.write("p.toml", kSmallConfig);
  SweepSpec spec = loadSweep(file, {"model.mass=1,2", "experiment.x0=[1.0, 0.0],[0.0, 1.0]"});
  addPivotArgument(spec, "e_norm_rms:model.mass:experiment.x0@LQR soft");
  EXPECT_NO_THROW(validateSweep(spec, builtinRegistry()));
  addPivotArgument(spec, "e_norm:model.mass:experiment.x0@LQR soft");
  EXPECT_NE(messageOf([&] { validateSweep(spec, builtinRegistry()); })
                .find("--pivot e_norm:model.mass:experiment.x0@LQR soft: metric 'e_norm' is not a "
                      "table column (expected one of [table] columns: "),
            std::string::npos);
  spec.pivots.pop_back();
  spec.pivot_arguments.pop_back();
  addPivotArgument(spec, "e_norm_rms:model.mas:experiment.x0");
  EXPECT_EQ(messageOf([&] { validateSweep(spec, builtinRegistry()); }),
            "--pivot e_norm_rms:model.mas:experiment.x0: 'model.mas' is not a swept parameter "
            "(expected one of: model.mass, experiment.x0)");
}

TEST(Sweep, SyntaxErrorsNameTheFileLineAndKey) {
  TempDir dir("sweep");
  auto error = [&](const std::string& sweep, const std::vector<std::string>& sets = {}) {
    const auto file = dir.write("bad.toml", std::string(kSmallConfig) + sweep);
    return messageOf([&] {
      const SweepSpec spec = loadSweep(file, sets);
      validateSweep(spec, builtinRegistry());
    });
  };
  const int base_lines = 23;  // kSmallConfig's lines (the [sweep] starts on the next)
  std::string m = error("[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalus = [1.0]\n");
  EXPECT_NE(
      m.find("bad.toml:" + std::to_string(base_lines + 4) + ": unknown key 'sweep.grid[0].valus'"),
      std::string::npos)
      << m;
  m = error("[sweep]\nrepetitions = 0\n");
  EXPECT_NE(m.find("key 'sweep.repetitions': expected a positive integer"), std::string::npos) << m;
  m = error(
      "[sweep]\n[[sweep.grid]]\nkeys = [\"model.mass\", \"experiment.dt\"]\nvalues = [[1.0]]\n");
  EXPECT_NE(m.find("'sweep.grid[0].values[0]': expected an array of 2 values, one per key"),
            std::string::npos)
      << m;
  m = error(
      "[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [1.0]\n[[sweep.grid]]\nkey = "
      "\"model.mass\"\nvalues = [2.0]\n");
  EXPECT_NE(m.find("sweep key 'model.mass' is swept twice"), std::string::npos) << m;
  // A bad value is reported with the sweep's line and the loader's message.
  m = error("[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [1.0, -2.0]\n");
  EXPECT_NE(m.find("bad.toml:" + std::to_string(base_lines + 2) +
                   ": sweep key model.mass = -2.0: bad.toml:" + std::to_string(base_lines + 4) +
                   ": key 'model.mass': expected a positive number, got -2"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("mass"), std::string::npos) << m;
  // A misspelt key is the loader's unknown key.
  m = error(
      "[sweep]\n[[sweep.grid]]\nkey = \"controllers[LQR soft].weights.rr\"\nvalues = [[1.0]]\n");
  EXPECT_NE(m.find("unknown key 'controllers[0].weights.rr'"), std::string::npos) << m;
  m = error("[sweep]\n[[sweep.grid]]\nkey = \"controllers[MPC].horizon\"\nvalues = [1, 2]\n");
  EXPECT_NE(m.find("no element of 'controllers' is named \"MPC\""), std::string::npos) << m;
  // Pivots are checked against the parameters, controllers and table columns.
  const std::string axes =
      "[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [1.0, 2.0]\n"
      "[[sweep.grid]]\nkey = \"experiment.dt\"\nvalues = [0.01, 0.02]\n";
  m = error(axes +
            "[[sweep.pivot]]\nmetric = \"e_norm_rms\"\nrows = \"model.mass\"\ncolumns = \"dt\"\n");
  EXPECT_NE(m.find("'dt' is not a swept parameter (expected one of: model.mass, experiment.dt)"),
            std::string::npos)
      << m;
  m = error(axes +
            "[[sweep.pivot]]\nmetric = \"e_norm_rms\"\nrows = \"model.mass\"\ncolumns = "
            "\"experiment.dt\"\n");
  EXPECT_NE(m.find("expected controller = one of: LQR soft, LQR stiff"), std::string::npos) << m;
  m = error(
      axes +
      "[[sweep.pivot]]\nmetric = \"e_rms\"\nrows = \"model.mass\"\ncolumns = \"experiment.dt\"\n"
      "controller = \"LQR soft\"\n");
  EXPECT_NE(m.find("metric 'e_rms' is not a table column"), std::string::npos) << m;
  // Command-line arguments.
  m = error("", {"model.mass"});
  EXPECT_NE(m.find("--set model.mass: expected KEY=VALUE or KEY=V1,V2,..."), std::string::npos)
      << m;
  m = error("", {"model.mass=1,x"});
  EXPECT_NE(m.find("--set model.mass=1,x: sweep key model.mass = x: "), std::string::npos) << m;
}

TEST(Sweep, AnExperimentRunOnASweepFileSaysToUseTheSweepCommand) {
  TempDir dir("sweep");
  const auto file = dir.write("s.toml", sweepConfig());
  const std::string m = messageOf([&] { loadExperiment(file, builtinRegistry()); });
  EXPECT_NE(m.find("s.toml:25: key 'sweep': this file is a sweep; run it with `octane sweep"),
            std::string::npos)
      << m;
}

TEST(Sweep, CsvReaderReadsQuotedFields) {
  const auto rows = parseCsv("a,b,c\n\"x, y\",\"say \"\"hi\"\"\",\n1,2,3\r\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"x, y", "say \"hi\"", ""}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"1", "2", "3"}));
}

}  // namespace
}  // namespace octane::experiments
