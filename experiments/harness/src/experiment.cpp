#include "octane/experiments/harness/experiment.hpp"

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "octane/experiments/harness/build_info.hpp"
#include "octane/experiments/harness/recorder.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/overrides.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"

namespace octane::experiments {

namespace {

/// Errors from factories and validate() get the file and table prefixed, unless they already
/// carry them.
template <class F>
auto withContext(const std::string& file, const std::string& where, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(file, 0) == 0) throw;
    throw Error(file + ": " + where + ": " + what);
  }
}

/// `base` with the keys of `overrides` set; tables present in both are merged recursively.
void mergeTables(TomlValue& base, const TomlValue& overrides) {
  for (const auto& [key, value] : overrides.as_table()) {
    auto& table = base.as_table();
    const auto it = table.find(key);
    if (it != table.end() && it->second.is_table() && value.is_table()) {
      mergeTables(it->second, value);
    } else {
      table[key] = value;
    }
  }
}

/// A model from its table (the factory's keys and the generic actuator limits input_lower and
/// input_upper); finishes the table.
ModelInstance buildModel(ConfigNode& model, const ModelFactory& make_model, const std::string& file,
                         const std::string& model_type) {
  (void)model.string("type");  // read by the caller; registered here for finish()
  ModelInstance instance = withContext(file, model.path(), [&] { return make_model(model); });
  const int nu = instance.model->nu();
  // Actuator limits for any model: the plant's saturation, the generic controllers' input
  // bounds and the violation metrics' default.
  if (model.has("input_lower") || model.has("input_upper")) {
    if (instance.saturate || instance.input_lower.size() > 0) {
      throw model.error(model.has("input_lower") ? "input_lower" : "input_upper",
                        "model type \"" + model_type +
                            "\" declares its own actuator limits (see its parameters)");
    }
    const double inf = std::numeric_limits<double>::infinity();
    const Vector lo = model.bounds("input_lower", nu, Vector::Constant(nu, -inf));
    const Vector hi = model.bounds("input_upper", nu, Vector::Constant(nu, inf));
    for (int i = 0; i < nu; ++i) {
      if (lo[i] > hi[i]) {
        throw model.error("input_upper", "expected input_lower <= input_upper entrywise");
      }
    }
    instance.input_lower = lo;
    instance.input_upper = hi;
    instance.saturate = [lo, hi](VectorRef u) { u = u.cwiseMax(lo).cwiseMin(hi); };
  } else {
    model.bounds("input_lower", nu, Vector());  // registers the keys for finish()'s message
    model.bounds("input_upper", nu, Vector());
  }
  model.finish();
  return instance;
}

/// [plant.faults] onto PlantFaults; the keys are checked here, the rest by PlantFaults::validate.
PlantFaults readFaults(ConfigNode& node, const ContinuousDynamics& model, const Vector& lower,
                       const Vector& upper, double dt) {
  PlantFaults f;
  const int nx = model.nx();
  f.noise_std = node.vector("noise_std", nx, Vector());
  for (Eigen::Index i = 0; i < f.noise_std.size(); ++i) {
    if (f.noise_std[i] < 0.0) throw node.error("noise_std", "expected standard deviations >= 0");
  }
  f.bias = node.vector("bias", nx, Vector());
  const long seed = node.integer("seed", 0);
  if (seed < 0) throw node.error("seed", "expected an integer >= 0");
  f.seed = static_cast<std::uint64_t>(seed);
  const bool from_compute_time =
      node.choice("delay", {"fixed", "compute_time"}, "fixed") == "compute_time";
  f.delay = from_compute_time ? DelayMode::ComputeTime : DelayMode::Fixed;
  if (from_compute_time && node.has("latency")) {
    throw node.error("latency",
                     "expected no latency with delay = \"compute_time\" (the "
                     "measured compute time is the latency)");
  }
  f.latency = node.nonNegativeNumber("latency", 0.0);
  if (f.latency > dt * (1.0 + 1e-12)) {
    std::ostringstream os;
    os << "expected a latency between 0 and the sample time dt = " << dt << " s, got " << f.latency
       << " s";
    throw node.error("latency", os.str());
  }
  if (node.has("actuators")) {
    const std::vector<std::string>& inputs = model.inputNames();
    for (ConfigNode& a : node.tables("actuators")) {
      ActuatorFault fault;
      const std::string input = a.string("input");
      const auto it = std::find(inputs.begin(), inputs.end(), input);
      if (it == inputs.end()) {
        throw a.error("input",
                      "unknown input \"" + input + "\" (expected one of: " + joined(inputs) + ")");
      }
      fault.input = static_cast<int>(it - inputs.begin());
      const std::string kind = a.choice("kind", {"lost", "stuck", "limit"}, "lost");
      fault.kind = kind == "lost"    ? ActuatorFault::Kind::Lost
                   : kind == "stuck" ? ActuatorFault::Kind::Stuck
                                     : ActuatorFault::Kind::Limit;
      fault.time = a.nonNegativeNumber("time", 0.0);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const auto only = [&](const char* key, ActuatorFault::Kind k) {
        if (a.has(key) && fault.kind != k) {
          throw a.error(key, std::string("applies to kind = \"") + toString(k) +
                                 "\" only, this fault is \"" + kind + "\"");
        }
      };
      only("value", ActuatorFault::Kind::Stuck);
      only("scale", ActuatorFault::Kind::Limit);
      only("lower", ActuatorFault::Kind::Limit);
      only("upper", ActuatorFault::Kind::Limit);
      if (const double v = a.number("value", nan); !std::isnan(v)) fault.value = v;
      fault.scale = a.positiveNumber("scale", 1.0);
      if (const double v = a.number("lower", nan); !std::isnan(v)) fault.lower = v;
      if (const double v = a.number("upper", nan); !std::isnan(v)) fault.upper = v;
      if (fault.kind == ActuatorFault::Kind::Limit && !a.has("scale") && !a.has("lower") &&
          !a.has("upper")) {
        throw a.error("kind", "a limit fault needs scale, or lower and upper");
      }
      a.finish();
      f.actuators.push_back(fault);
    }
  }
  node.finish();
  withContext(node.file(), node.path(), [&] { f.validate(nx, model.nu(), lower, upper); });
  return f;
}

}  // namespace

std::string pathComponentProblem(const std::string& name) {
  if (name.empty()) return "expected a non-empty name";
  if (name == "." || name == "..") {
    return "\"" + name + "\" is not a folder name of its own (it names a folder of results)";
  }
  if (name.find_first_of(std::string("/\\\0", 3)) != std::string::npos) {
    return "expected a name without '/', '\\' or NUL (it names a folder of results), got \"" +
           name + "\"";
  }
  return "";
}

void ExperimentSettings::validate() const {
  if (const std::string problem = pathComponentProblem(name); !problem.empty()) {
    throw Error("experiment.name: " + problem);
  }
  for (char ch : name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.')) {
      throw Error("experiment.name: expected letters, digits, '_', '-' or '.', got \"" + name +
                  "\"");
    }
  }
  if (output.empty()) throw Error("experiment.output: expected a non-empty folder name");
  RunSettings run{duration, dt, x0};
  run.validate();
  // Checked before any record is allocated: a run keeps every sample in memory.
  if (duration / dt > static_cast<double>(kMaxRunSteps)) {
    char steps[32];
    std::snprintf(steps, sizeof steps, "%.4g", duration / dt);
    throw Error("experiment.duration / experiment.dt: " + std::string(steps) +
                " steps, more than the " + std::to_string(kMaxRunSteps) + " a run may have");
  }
}

std::vector<std::string> defaultTableColumns(const std::vector<std::string>& input_names) {
  std::vector<std::string> keys;
  for (const auto& n : input_names) keys.push_back("u_rms." + n);
  for (const auto& n : input_names) keys.push_back("u_peak." + n);
  for (const char* k :
       {"e_norm_rms", "e_norm_final", "compute_median", "compute_p99", "compute_max", "failures"}) {
    keys.emplace_back(k);
  }
  return keys;
}

std::string fileSafeName(const std::string& name) {
  std::string out;
  for (char ch : name) {
    const bool keep = std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.';
    out += keep ? ch : '_';
  }
  if (out.empty() || out == "." || out == "..") out = "_" + out;
  return out;
}

Experiment loadExperiment(const std::filesystem::path& path, const ExperimentRegistry& registry) {
  const TomlValue root_value = parseTomlFile(path);
  if (root_value.is_table() && root_value.as_table().count("sweep") > 0) {
    const auto line = root_value.as_table().at("sweep").location().line();
    throw Error(path.filename().string() + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                ": key 'sweep': this file is a sweep; run it with `octane sweep " + path.string() +
                " --output DIR`");
  }
  return loadExperiment(root_value, path, registry);
}

Experiment loadExperiment(const std::filesystem::path& path,
                          const std::vector<std::string>& overrides,
                          const ExperimentRegistry& registry) {
  if (overrides.empty()) return loadExperiment(path, registry);
  TomlValue root = parseTomlFile(path);
  if (root.is_table() && root.as_table().count("sweep") > 0) return loadExperiment(path, registry);
  applyOverrides(root, overrides);
  return loadExperiment(root, path, registry);
}

namespace {

/// [plant]: the simulator's settings, saturation, the plant's own model and faults.
void readPlant(ConfigNode& root, const TomlValue& root_value, Experiment& e,
               const ModelFactory& make_model, const std::string& file,
               const std::string& model_type) {
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nx = dynamics.nx();
  const int nu = dynamics.nu();
  ConfigNode plant = root.optionalTable("plant");
  e.plant.method = plant.choice("method", {"bdf", "adams"}, "bdf") == "bdf"
                       ? solvers::CvodeMethod::Bdf
                       : solvers::CvodeMethod::Adams;
  e.plant.rtol = plant.positiveNumber("rtol", e.plant.rtol);
  e.plant.atol = plant.positiveNumber("atol", e.plant.atol);
  e.plant.max_steps = plant.positiveInteger("max_steps", e.plant.max_steps);
  e.plant.max_step_size = plant.nonNegativeNumber("max_step_size", e.plant.max_step_size);
  e.saturate_inputs = plant.boolean("saturate_inputs", false);
  if (e.saturate_inputs && !e.model.saturate) {
    throw plant.error("saturate_inputs", "model type \"" + model_type +
                                             "\" has no actuator limits to saturate against");
  }
  if (plant.has("model")) {
    // The plant's model: [model] with [plant.model]'s keys replacing (or adding to) its own,
    // sub-tables merged key by key (e.g. [plant.model.parameters] "load.mass" = 6.0).
    const TomlValue& overrides = root_value.at("plant").at("model");
    if (!overrides.is_table()) throw plant.error("model", "expected a table of [model] keys");
    if (overrides.as_table().count("type") > 0) {
      throw plant.error("model", "expected no type: the plant's model is [model]'s type \"" +
                                     model_type + "\" with other parameters");
    }
    TomlValue merged = root_value.at("model");
    mergeTables(merged, overrides);
    ConfigNode plant_model(merged, file, "plant.model");
    e.plant_model = buildModel(plant_model, make_model, file, model_type);
    plant.optionalTable("model");
    if (e.plant_model.model->nx() != nx || e.plant_model.model->nu() != nu) {
      throw plant.error("model", "the plant's model has other sizes than [model]'s");
    }
  }
  if (plant.has("faults")) {
    ConfigNode faults = plant.optionalTable("faults");
    const ModelInstance& actual = e.plant_model.model ? e.plant_model : e.model;
    e.faults =
        readFaults(faults, *actual.model, actual.input_lower, actual.input_upper, e.settings.dt);
  }
  plant.finish();
  // cvodesIntegrator() validates the settings and, in a build without SUNDIALS, says at load that
  // the plant simulator (CVODES) is not available.
  withContext(file, "plant", [&] { (void)solvers::cvodesIntegrator(e.plant); });
}

/// [reference], of the model's sizes.
void readReference(ConfigNode& root, Experiment& e, const ExperimentRegistry& registry,
                   const std::string& file, const std::filesystem::path& path, bool x0_given) {
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nx = dynamics.nx();
  const int nu = dynamics.nu();
  ConfigNode reference = root.optionalTable("reference");
  const std::string reference_type = reference.string("type", "constant");
  const ReferenceContextFactory* make_reference = registry.reference(reference_type);
  if (make_reference == nullptr) {
    throw reference.error("type", "unknown reference type \"" + reference_type +
                                      "\" (expected one of: " + joined(registry.referenceTypes()) +
                                      ")");
  }
  const ReferenceContext context{dynamics,
                                 e.settings.dt,
                                 e.settings.duration,
                                 x0_given ? e.settings.x0 : Vector(),
                                 e.model.input_lower,
                                 e.model.input_upper,
                                 e.model.state_lower,
                                 e.model.state_upper,
                                 path.parent_path()};
  e.reference =
      withContext(file, "reference", [&] { return (*make_reference)(reference, context); });
  reference.finish();
  if (e.reference->nx() != nx || e.reference->nu() != nu) {
    throw Error(file + ": reference: expected nx=" + std::to_string(nx) + ", nu=" +
                std::to_string(nu) + " (the model's), got nx=" + std::to_string(e.reference->nx()) +
                ", nu=" + std::to_string(e.reference->nu()));
  }
}

/// [metrics] (input bounds, by default the model's actuator limits) and [table].
void readMetricsAndTable(ConfigNode& root, Experiment& e) {
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nu = dynamics.nu();
  ConfigNode metrics = root.optionalTable("metrics");
  if (metrics.has("input_lower") || metrics.has("input_upper")) {
    e.metrics.input_lower = metrics.vector("input_lower", nu);
    e.metrics.input_upper = metrics.vector("input_upper", nu);
    for (int i = 0; i < nu; ++i) {
      if ((*e.metrics.input_lower)[i] > (*e.metrics.input_upper)[i]) {
        throw metrics.error("input_upper", "expected input_lower <= input_upper entrywise");
      }
    }
  } else {
    metrics.vector("input_lower", nu, Vector());  // registers the keys for finish()'s message
    metrics.vector("input_upper", nu, Vector());
    if (e.model.input_lower.size() == nu) {  // default: the model's actuator limits
      e.metrics.input_lower = e.model.input_lower;
      e.metrics.input_upper = e.model.input_upper;
    }
  }
  metrics.finish();
  e.metrics.state_units = e.model.state_units;
  e.metrics.input_units = e.model.input_units;

  ConfigNode table = root.optionalTable("table");
  e.table_columns = table.strings("columns", defaultTableColumns(dynamics.inputNames()));
  if (e.table_columns.empty()) throw table.error("columns", "expected at least one metric key");
  e.table_baseline = table.string("baseline", "");
  table.finish();
}

/// [[controllers]], in file order; returns their names.
std::vector<std::string> readControllers(ConfigNode& root, Experiment& e,
                                         const ExperimentRegistry& registry,
                                         const std::string& file, const Vector& x_ref0,
                                         const Vector& u_ref0) {
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nx = dynamics.nx();
  const int nu = dynamics.nu();
  const ExperimentSettings& s = e.settings;
  std::vector<std::string> names;
  std::vector<std::string> dirs;
  for (ConfigNode& c : root.tables("controllers")) {
    const std::string type = c.string("type");
    const std::string name = c.string("name");
    if (const std::string problem = pathComponentProblem(name); !problem.empty()) {
      throw c.error("name", problem);
    }
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw c.error("name", "expected a unique controller name, \"" + name + "\" is used twice");
    }
    if (std::find(dirs.begin(), dirs.end(), fileSafeName(name)) != dirs.end()) {
      throw c.error("name", "\"" + name + "\" gives the same results folder (" +
                                fileSafeName(name) + ") as another controller");
    }
    const ControllerFactory* make = registry.controller(type);
    if (make == nullptr) {
      throw c.error("type", "unknown controller type \"" + type +
                                "\" (expected one of: " + joined(registry.controllerTypes()) + ")");
    }
    const ControllerContext context{dynamics,
                                    *e.reference,
                                    s.dt,
                                    s.duration,
                                    name,
                                    x_ref0,
                                    u_ref0,
                                    e.model.input_lower,
                                    e.model.input_upper,
                                    e.model.state_lower,
                                    e.model.state_upper};
    auto controller =
        withContext(file, c.path() + " ('" + name + "')", [&] { return (*make)(c, context); });
    c.finish();
    if (!controller || controller->nx() != nx || controller->nu() != nu) {
      throw Error(file + ": " + c.path() + ": the factory for type '" + type +
                  "' did not build a controller of the model's size");
    }
    names.push_back(name);
    dirs.push_back(fileSafeName(name));
    e.controllers.push_back(std::move(controller));
  }
  return names;
}

/// Fails now, before any run, if a table column does not exist.
void checkTableColumns(const Experiment& e, const std::string& file) {
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nx = dynamics.nx();
  const int nu = dynamics.nu();
  RunRecord probe;
  probe.controller = "probe";
  probe.state_names = dynamics.stateNames();
  probe.input_names = dynamics.inputNames();
  probe.t = Vector::Zero(2);
  probe.x = Matrix::Zero(nx, 2);
  probe.x_ref = Matrix::Zero(nx, 2);
  probe.u = Matrix::Zero(nu, 1);
  probe.u_ref = Matrix::Zero(nu, 1);
  probe.stats.resize(1);
  probe.compute_time = Vector::Zero(1);
  withContext(file, "table.columns", [&] {
    RunMetrics probe_metrics = computeMetrics(probe, e.metrics);
    probe_metrics.extra = e.analysis.metrics;
    makeComparisonTable({probe_metrics}, e.table_columns);
  });
}

}  // namespace

Experiment loadExperiment(const TomlValue& root_value, const std::filesystem::path& path,
                          const ExperimentRegistry& registry) {
  const std::string file = path.filename().string();
  Experiment e;
  e.source = path;
  ConfigNode root(root_value, file, "");
  // `plugins`: loaded into the registry by the program before (plugin_loader.hpp); recorded
  // with absolute paths, so that the metadata and a dump's embedded file name the same files
  // from anywhere.
  const std::vector<std::filesystem::path> plugins = pluginPaths(root_value, path);
  root.strings("plugins", {});
  for (const auto& plugin : plugins) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(plugin, ec);
    const auto& loaded = registry.plugins();
    if (std::find(loaded.begin(), loaded.end(), ec ? plugin : canonical) == loaded.end()) {
      throw root.error("plugins", "plug-in '" + plugin.string() +
                                      "' is not loaded (`octane` loads a file's plug-ins; a "
                                      "program of one's own calls loadPlugins(pluginPaths(file), "
                                      "registry) before loadExperiment, plugin_loader.hpp)");
    }
  }
  if (plugins.empty()) {
    e.config = tomlToJson(root_value);
    e.config_toml = tomlText(root_value);
  } else {
    TomlValue absolute = root_value;
    setPluginPaths(absolute, plugins);
    e.config = tomlToJson(absolute);
    e.config_toml = tomlText(absolute);
  }

  // [model] first: the sizes of x0, the reference and the weights depend on it.
  ConfigNode model = root.table("model");
  const std::string model_type = model.string("type");
  const ModelFactory* make_model = registry.model(model_type);
  if (make_model == nullptr) {
    throw model.error("type", "unknown model type \"" + model_type +
                                  "\" (expected one of: " + joined(registry.modelTypes()) + ")");
  }
  e.model = buildModel(model, *make_model, file, model_type);
  const ContinuousDynamics& dynamics = *e.model.model;
  const int nx = dynamics.nx();
  const int nu = dynamics.nu();

  ConfigNode experiment = root.table("experiment");
  ExperimentSettings& s = e.settings;
  s.name = experiment.string("name");
  s.duration = experiment.positiveNumber("duration", s.duration);
  s.dt = experiment.positiveNumber("dt", s.dt);
  s.output = experiment.string("output", s.output);
  // x0 defaults to the reference state at t = 0 (read after the reference below).
  const bool x0_given = experiment.has("x0");
  s.x0 = experiment.vector("x0", nx, Vector::Zero(nx));
  experiment.finish();
  withContext(file, "experiment", [&] { s.validate(); });

  readPlant(root, root_value, e, *make_model, file, model_type);
  readReference(root, e, registry, file, path, x0_given);
  readMetricsAndTable(root, e);

  const AttachmentContext attachment_context{s.name, path, e.config_toml};
  for (const auto& attachment : registry.attachments()) {
    // Not a structured binding: clang 14 (make fuzz) cannot capture one in the lambda.
    const std::string& table_name = attachment.first;
    const AttachmentFactory& make_attachment = attachment.second;
    ConfigNode table = root.optionalTable(table_name);
    e.attachments.push_back(
        withContext(file, table_name, [&] { return make_attachment(table, attachment_context); }));
    table.finish();
  }

  Vector x_ref0(nx);
  Vector u_ref0(nu);
  e.reference->evaluate(0.0, x_ref0, u_ref0);
  if (!x0_given) s.x0 = x_ref0;
  const std::vector<std::string> names = readControllers(root, e, registry, file, x_ref0, u_ref0);
  root.finish();
  if (!e.table_baseline.empty() &&
      std::find(names.begin(), names.end(), e.table_baseline) == names.end()) {
    throw Error(file + ": key 'table.baseline': expected the name of a controller, got \"" +
                e.table_baseline + "\" (controllers: " + joined(names) + ")");
  }
  if (const AnalysisFactory* make_analysis = registry.analysis(model_type)) {
    e.analysis =
        withContext(file, "model", [&] { return (*make_analysis)(dynamics, *e.reference); });
  }

  checkTableColumns(e, file);
  return e;
}

namespace {

/// What a plot or table of any experiment needs to know of its model: names, units and actuator
/// limits (null where a bound is infinite or the model declares none).
nlohmann::json modelJson(const ModelInstance& model) {
  const auto bound = [](const Vector& v, Eigen::Index i) -> nlohmann::json {
    if (v.size() <= i || !std::isfinite(v[i])) return nullptr;
    return v[i];
  };
  nlohmann::json lower = nlohmann::json::array();
  nlohmann::json upper = nlohmann::json::array();
  for (Eigen::Index i = 0; i < model.model->nu(); ++i) {
    lower.push_back(bound(model.input_lower, i));
    upper.push_back(bound(model.input_upper, i));
  }
  return {{"name", model.model->name()},
          {"state_names", model.model->stateNames()},
          {"input_names", model.model->inputNames()},
          {"state_units", model.state_units},
          {"input_units", model.input_units},
          {"input_lower", lower},
          {"input_upper", upper}};
}

/// Fails before any computation when the results folder cannot be written.
void checkWritable(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error("results folder '" + dir.string() + "': cannot be created (" +
                (ec ? ec.message() : std::string("a file is in the way")) + ")");
  }
  const auto probe = dir / ".octane-write-test";
  {
    std::ofstream f(probe);
    if (!f || !(f << "x")) throw Error("results folder '" + dir.string() + "': not writable");
  }
  std::filesystem::remove(probe, ec);
}

/// One controller's run on a fresh plant: the runner, the attachments, the metrics and the run
/// folder (written aside and renamed). Appends its record, metrics and files to `out` and returns
/// its metadata.json.
nlohmann::json runController(Experiment& e, Controller& controller, const RunSettings& run,
                             const nlohmann::json& environment, RunObserver* observer,
                             ExperimentOutput& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A fresh plant per run: every controller starts from the same simulator state.
  const ModelInstance& actual = e.plant_model.model ? e.plant_model : e.model;
  SimulatedPlant simulated(*actual.model, e.plant);
  if (e.saturate_inputs) simulated.setInputSaturation(actual.saturate);
  std::optional<FaultyPlant> faulty;
  if (e.faults.any()) faulty.emplace(simulated, e.faults, actual.input_lower, actual.input_upper);
  Plant& plant = faulty ? static_cast<Plant&>(*faulty) : simulated;
  ClosedLoopRunner runner(plant, controller, *e.reference, run);

  // The run folder is written aside and renamed over the old one when it is complete; the
  // attachments (problem dumps) write there as the run goes.
  const std::string folder = fileSafeName(controller.name());
  const fs::path dir = out.directory / folder;
  const fs::path partial = out.directory / (".partial-" + folder);
  fs::remove_all(partial, ec);
  fs::create_directories(partial);
  // Attachments watch the controller's solves (one observer at a time: the first that wants
  // them) and write into the run folder as the run goes.
  SolveObserver* solve_observer = nullptr;
  for (auto& attachment : e.attachments) {
    SolveObserver* o = attachment->beginRun(controller.name(), partial);
    if (solve_observer == nullptr) solve_observer = o;
  }
  struct Detach {
    Controller* c;
    ~Detach() { c->setSolveObserver(nullptr); }
  } detach{&controller};
  if (solve_observer != nullptr) controller.setSolveObserver(solve_observer);
  const RunRecord& record = runner.run(observer);
  controller.setSolveObserver(nullptr);
  RunMetrics metrics = computeMetrics(record, e.metrics);
  const auto trajectory = partial / "trajectory.csv";
  const auto times = partial / "compute_times.csv";
  const auto meta = partial / "metadata.json";
  writeTrajectoryCsv(record, trajectory);
  writeComputeTimesCsv(record, times);
  std::vector<fs::path> analysis_files;
  if (e.analysis.run) {
    AnalysisResult analysis = e.analysis.run(record, partial);
    metrics.extra.insert(metrics.extra.end(), analysis.metrics.begin(), analysis.metrics.end());
    for (const auto& f : analysis.files) analysis_files.push_back(dir / fs::relative(f, partial));
  }
  nlohmann::json m = environment;
  m["experiment"] = e.settings.name;
  m["config_file"] = e.source.string();
  m["config"] = e.config;
  m["run"] = {{"controller", controller.name()},
              {"folder", folder},
              {"duration", e.settings.duration},
              {"dt", e.settings.dt},
              {"steps", record.steps()},
              {"files",
               {{"trajectory", trajectory.filename().string()},
                {"compute_times", times.filename().string()}}}};
  std::vector<fs::path> attached_files;
  for (auto& attachment : e.attachments) {
    for (const auto& f : attachment->endRun(m["run"])) attached_files.push_back(dir / f);
  }
  nlohmann::json metric_values = nlohmann::json::object();
  for (const auto& v : metrics.named()) {
    metric_values[v.key] = {{"value", v.value}, {"unit", v.unit}};
  }
  m["metrics"] = metric_values;
  m["run"]["end"] = toString(record.end);
  m["run"]["failed_every_sample"] = metrics.failed_every_sample;
  m["run"]["non_finite_steps"] =
      metrics.non_finite_state + metrics.non_finite_reference + metrics.non_finite_output;
  if (record.end != RunEnd::Completed) m["run"]["end_message"] = record.end_message;
  const solvers::IntegratorStats& integrator = simulated.simulator().stats();
  m["plant"] = {{"integrator", "CVODE"},
                {"steps", integrator.steps},
                {"rhs_evaluations", integrator.rhs_evaluations},
                {"jacobian_evaluations", integrator.jacobian_evaluations}};
  writeJsonFile(meta, m);
  fs::remove_all(dir, ec);
  fs::rename(partial, dir, ec);
  if (ec)
    throw Error("cannot rename '" + partial.string() + "' to '" + dir.string() +
                "': " + ec.message());
  out.files.insert(out.files.end(),
                   {dir / trajectory.filename(), dir / times.filename(), dir / meta.filename()});
  out.files.insert(out.files.end(), analysis_files.begin(), analysis_files.end());
  out.files.insert(out.files.end(), attached_files.begin(), attached_files.end());
  out.records.push_back(record);
  out.metrics.push_back(std::move(metrics));
  return m;
}

/// Removes the run folders an earlier run of the experiment owned and this one does not (a
/// renamed controller), so that no stale run is ever read as one of this run's.
void removeStaleRuns(const std::filesystem::path& directory,
                     const std::vector<std::string>& folders) {
  namespace fs = std::filesystem;
  const auto summary_path = directory / "experiment.json";
  std::error_code ec;
  if (!fs::exists(summary_path)) return;
  try {
    const nlohmann::json old = nlohmann::json::parse(readTextFile(summary_path));
    for (const auto& f : old.value("folders", std::vector<std::string>{})) {
      if (f.empty() || f.find('/') != std::string::npos || f == "." || f == "..") continue;
      if (std::find(folders.begin(), folders.end(), f) == folders.end())
        fs::remove_all(directory / f, ec);
    }
  } catch (const std::exception&) {
    // Not an experiment.json of ours: leave the folder alone.
  }
}

/// comparison.{md,csv,tex} and, with a baseline, comparison_relative.*.
void writeComparisonTables(const Experiment& e, ExperimentOutput& out) {
  out.table = makeComparisonTable(out.metrics, e.table_columns);
  // A run that ended early has its row computed over the samples it reached: say so.
  for (std::size_t r = 0; r < out.records.size(); ++r) {
    const RunRecord& record = out.records[r];
    if (record.end != RunEnd::Completed) out.table.addNote(record.end_message);
    if (out.metrics[r].failed_every_sample) {
      std::string note = record.controller;
      note += ": no sample succeeded (first status: ";
      note += toString(record.stats.front().status);
      note += ")";
      out.table.addNote(note);
    }
  }
  const auto md = out.directory / "comparison.md";
  const auto csv = out.directory / "comparison.csv";
  const auto tex = out.directory / "comparison.tex";
  writeFileAtomically(md, out.table.markdown());
  writeFileAtomically(csv, out.table.csv());
  writeFileAtomically(tex, out.table.latex());
  out.files.insert(out.files.end(), {md, csv, tex});
  if (!e.table_baseline.empty()) {
    out.relative = relativeTable(out.table, e.table_baseline);
    const auto rmd = out.directory / "comparison_relative.md";
    const auto rcsv = out.directory / "comparison_relative.csv";
    const auto rtex = out.directory / "comparison_relative.tex";
    writeFileAtomically(rmd, out.relative->markdown(3));
    writeFileAtomically(rcsv, out.relative->csv());
    writeFileAtomically(rtex, out.relative->latex(3));
    out.files.insert(out.files.end(), {rmd, rcsv, rtex});
  }
}

}  // namespace

ExperimentOutput runExperiment(Experiment& e, const std::filesystem::path& output_root,
                               RunObserver* observer) {
  namespace fs = std::filesystem;
  ExperimentOutput out;
  out.directory = output_root / e.settings.name;
  checkWritable(out.directory);
  const nlohmann::json environment = environmentJson();
  const RunSettings run{e.settings.duration, e.settings.dt, e.settings.x0};

  // The run folders this experiment owns; an earlier run of it may have owned others (a renamed
  // controller): those are removed, so that no stale run is ever read as one of this run's.
  std::vector<std::string> folders;
  for (const auto& c : e.controllers) folders.push_back(fileSafeName(c->name()));
  const auto summary_path = out.directory / "experiment.json";
  removeStaleRuns(out.directory, folders);
  std::error_code ec;
  nlohmann::json summary = environment;
  summary["experiment"] = e.settings.name;
  summary["config_file"] = e.source.string();
  summary["config"] = e.config;
  summary["model"] = modelJson(e.model);
  summary["status"] = "incomplete";
  summary["folders"] = folders;
  summary["runs"] = nlohmann::json::array();
  // Until the last table is written the folder says it is incomplete (a crash, SIGINT).
  writeFileAtomically(summary_path, summary.dump(2) + "\n");
  for (const char* f :
       {"comparison.md", "comparison.csv", "comparison.tex", "comparison_relative.md",
        "comparison_relative.csv", "comparison_relative.tex"}) {
    fs::remove(out.directory / f, ec);
  }

  nlohmann::json runs = nlohmann::json::array();
  try {
    for (auto& controller : e.controllers) {
      const nlohmann::json m = runController(e, *controller, run, environment, observer, out);
      runs.push_back(m["run"]);
      summary["runs"] = runs;
      writeFileAtomically(summary_path, summary.dump(2) + "\n");
    }

    writeComparisonTables(e, out);
  } catch (const std::exception& failure) {
    summary["error"] = failure.what();
    writeFileAtomically(summary_path, summary.dump(2) + "\n");
    throw;
  }
  summary["status"] = "complete";
  writeFileAtomically(summary_path, summary.dump(2) + "\n");
  out.files.push_back(summary_path);
  return out;
}

std::string failureSummary(const ExperimentOutput& output) {
  std::ostringstream text;
  for (const auto& record : output.records) {
    int failed = 0;
    int first = -1;
    for (std::size_t k = 0; k < record.stats.size(); ++k) {
      if (record.stats[k].status == SolveStatus::Success) continue;
      if (failed++ == 0) first = static_cast<int>(k);
    }
    if (failed == 0) continue;
    const auto& s = record.stats[static_cast<std::size_t>(first)];
    text << "\n"
         << record.controller << ": " << failed << " of " << record.stats.size()
         << " samples did not succeed; the first at t = " << record.t[first]
         << " s: " << toString(s.status);
    if (!s.detailText().empty()) text << " (" << s.detailText() << ")";
    text << "\n";
  }
  return text.str();
}

bool anyRunEndedEarly(const ExperimentOutput& output) {
  return std::any_of(output.records.begin(), output.records.end(),
                     [](const RunRecord& r) { return r.end != RunEnd::Completed; });
}

std::vector<std::string> runsFailingEverySample(const ExperimentOutput& output) {
  std::vector<std::string> names;
  for (const auto& m : output.metrics) {
    if (m.failed_every_sample) names.push_back(m.name);
  }
  return names;
}

bool anyRunFailed(const ExperimentOutput& output) {
  return anyRunEndedEarly(output) || !runsFailingEverySample(output).empty();
}

}  // namespace octane::experiments
