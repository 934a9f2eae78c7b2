#include "octane/experiments/batch/sweep.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/overrides.hpp"
#include "sweep_folder.hpp"

namespace octane::experiments {

namespace {

/// "file:line: " of a value read from the file, "file: " otherwise.
std::string where(const std::string& file, const TomlValue& v) {
  const auto line = v.location().line();
  if (line == 0 || v.location().file_name() == "unknown file") return file + ": ";
  return file + ":" + std::to_string(line) + ": ";
}

/// A short text for a value, for messages and Markdown cells: TOML syntax, one line.
std::string valueText(const TomlValue& v) {
  if (v.is_string()) return v.as_string().str;
  if (v.is_array() || v.is_table()) return tomlToJson(v).dump();  // one line
  std::string s = toml::format(v, 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::vector<std::string> SweepAxis::columns() const {
  if (!name.empty()) return {name};
  return keys;
}

std::vector<std::string> SweepSpec::parameters() const {
  std::vector<std::string> out;
  for (const auto& a : axes) {
    for (const auto& c : a.columns()) out.push_back(c);
  }
  if (repetitions > 1) out.emplace_back(kRepetitionKey);
  return out;
}

std::size_t SweepSpec::size() const {
  // Saturating, so that a grid too large to count is still too large.
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  std::size_t n = static_cast<std::size_t>(repetitions);
  for (const auto& a : axes) {
    if (!a.values.empty() && n > kMax / a.values.size()) return kMax;
    n *= a.values.size();
  }
  return n;
}

void SweepSpec::checkSize() const {
  const std::size_t n = size();
  if (n <= max_points) return;
  std::string sizes;
  for (const auto& a : axes) sizes += std::to_string(a.values.size()) + " x ";
  sizes += std::to_string(repetitions) + " repetition" + (repetitions == 1 ? "" : "s");
  throw Error(
      file + ": the sweep has " +
      (n == std::numeric_limits<std::size_t>::max() ? std::string("too many") : std::to_string(n)) +
      " points (" + sizes + "), more than the limit of " + std::to_string(max_points) +
      " (--max-points N allows more)");
}

namespace {

void checkAxes(const SweepSpec& spec);

void checkKnown(const std::string& file, const TomlValue& table, const std::string& path,
                const std::vector<std::string>& known) {
  for (const auto& [k, v] : table.as_table()) {
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      throw Error(where(file, v) + "unknown key '" + path + "." + k +
                  "' (expected one of: " + joined(known) + ")");
    }
  }
}

const TomlValue* member(const TomlValue& table, const std::string& key) {
  const auto& t = table.as_table();
  const auto it = t.find(key);
  return it == t.end() ? nullptr : &it->second;
}

std::string stringOf(const std::string& file, const TomlValue& v, const std::string& key) {
  if (!v.is_string() || v.as_string().str.empty()) {
    throw Error(where(file, v) + "key '" + key + "': expected a non-empty string");
  }
  return v.as_string().str;
}

const TomlValue::array_type& arrayOf(const std::string& file, const TomlValue& v,
                                     const std::string& key, const char* expected) {
  if (!v.is_array() || v.as_array().empty()) {
    throw Error(where(file, v) + "key '" + key + "': expected " + expected);
  }
  return v.as_array();
}

SweepAxis readAxis(const std::string& file, const TomlValue& entry, const std::string& path) {
  if (!entry.is_table()) throw Error(where(file, entry) + "key '" + path + "': expected a table");
  checkKnown(file, entry, path, {"key", "keys", "values", "labels", "name", "points"});
  SweepAxis axis;
  axis.where = where(file, entry);
  const TomlValue* key = member(entry, "key");
  const TomlValue* keys = member(entry, "keys");
  const TomlValue* values = member(entry, "values");
  const TomlValue* points = member(entry, "points");
  const int kinds = (key != nullptr) + (keys != nullptr) + (points != nullptr);
  if (kinds != 1) {
    throw Error(axis.where + "key '" + path +
                "': expected exactly one of 'key' (with values), 'keys' (with values) or 'points'");
  }
  if (points != nullptr) {
    if (values != nullptr) {
      throw Error(where(file, *values) + "key '" + path + ".values': not used with 'points'");
    }
    const auto& list = arrayOf(file, *points, path + ".points", "a non-empty array of tables");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string p = path + ".points[" + std::to_string(i) + "]";
      if (!list[i].is_table() || list[i].as_table().empty()) {
        throw Error(where(file, list[i]) + "key '" + p +
                    "': expected a table of key = value (e.g. { \"model.mass\" = 2.0 })");
      }
      std::vector<std::pair<std::string, TomlValue>> value;
      for (const auto& [k, v] : list[i].as_table()) {
        value.emplace_back(k, v);
        if (std::find(axis.keys.begin(), axis.keys.end(), k) == axis.keys.end())
          axis.keys.push_back(k);
      }
      axis.values.push_back(std::move(value));
    }
  } else {
    if (key != nullptr) {
      axis.keys.push_back(stringOf(file, *key, path + ".key"));
    } else {
      const auto& list = arrayOf(file, *keys, path + ".keys", "a non-empty array of keys");
      for (std::size_t i = 0; i < list.size(); ++i) {
        axis.keys.push_back(stringOf(file, list[i], path + ".keys[" + std::to_string(i) + "]"));
      }
    }
    if (values == nullptr)
      throw Error(axis.where + "missing key '" + path + ".values' (expected an array)");
    const auto& list = arrayOf(file, *values, path + ".values", "a non-empty array of values");
    for (std::size_t i = 0; i < list.size(); ++i) {
      std::vector<std::pair<std::string, TomlValue>> value;
      if (key != nullptr) {
        value.emplace_back(axis.keys[0], list[i]);
      } else {
        if (!list[i].is_array() || list[i].as_array().size() != axis.keys.size()) {
          throw Error(where(file, list[i]) + "key '" + path + ".values[" + std::to_string(i) +
                      "]': expected an array of " + std::to_string(axis.keys.size()) +
                      " values, one per key");
        }
        for (std::size_t k = 0; k < axis.keys.size(); ++k) {
          value.emplace_back(axis.keys[k], list[i].as_array()[k]);
        }
      }
      axis.values.push_back(std::move(value));
    }
  }
  for (const auto& k : axis.keys) {
    try {
      checkConfigKey(k);
    } catch (const Error& e) {
      throw Error(axis.where + "sweep " + e.what());
    }
  }
  if (const TomlValue* name = member(entry, "name"))
    axis.name = stringOf(file, *name, path + ".name");
  if (const TomlValue* labels = member(entry, "labels")) {
    const auto& list = arrayOf(file, *labels, path + ".labels", "a non-empty array of strings");
    if (axis.name.empty()) {
      throw Error(where(file, *labels) + "key '" + path +
                  ".labels': labels need a 'name' (the column)");
    }
    if (list.size() != axis.values.size()) {
      throw Error(where(file, *labels) + "key '" + path + ".labels': expected " +
                  std::to_string(axis.values.size()) + " labels, one per value, got " +
                  std::to_string(list.size()));
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      axis.labels.push_back(stringOf(file, list[i], path + ".labels[" + std::to_string(i) + "]"));
    }
    const std::set<std::string> unique(axis.labels.begin(), axis.labels.end());
    if (unique.size() != axis.labels.size()) {
      throw Error(where(file, *labels) + "key '" + path + ".labels': expected distinct labels");
    }
  } else if (!axis.name.empty() && (axis.keys.size() > 1 || points != nullptr)) {
    // A named axis of several keys: labels "1", "2", ... unless given.
    for (std::size_t i = 0; i < axis.values.size(); ++i)
      axis.labels.push_back(std::to_string(i + 1));
  }
  return axis;
}

}  // namespace

SweepSpec loadSweep(const std::filesystem::path& path,
                    const std::vector<std::string>& set_arguments, std::size_t max_points) {
  return loadSweep(parseTomlFile(path), path, set_arguments, max_points);
}

SweepSpec loadSweep(TomlValue root_value, const std::filesystem::path& path,
                    const std::vector<std::string>& set_arguments, std::size_t max_points) {
  SweepSpec spec;
  spec.max_points = max_points;
  spec.source = path;
  spec.file = path.filename().string();
  spec.set_arguments = set_arguments;
  spec.base = std::move(root_value);
  if (!spec.base.is_table()) throw Error(spec.file + ": expected a TOML table");
  auto& root = spec.base.as_table();
  const auto sweep_it = root.find("sweep");
  if (sweep_it != root.end()) {
    const TomlValue sweep = sweep_it->second;
    root.erase(sweep_it);
    if (!sweep.is_table()) throw Error(where(spec.file, sweep) + "key 'sweep': expected a table");
    checkKnown(spec.file, sweep, "sweep", {"repetitions", "grid", "pivot"});
    if (const TomlValue* r = member(sweep, "repetitions")) {
      if (!r->is_integer() || r->as_integer() < 1) {
        throw Error(where(spec.file, *r) + "key 'sweep.repetitions': expected a positive integer");
      }
      if (static_cast<std::uint64_t>(r->as_integer()) > max_points) {
        throw Error(where(spec.file, *r) + "key 'sweep.repetitions': " +
                    std::to_string(r->as_integer()) + " is more than the limit of " +
                    std::to_string(max_points) + " points (--max-points N allows more)");
      }
      spec.repetitions = static_cast<int>(r->as_integer());
    }
    if (const TomlValue* grid = member(sweep, "grid")) {
      const auto& list =
          arrayOf(spec.file, *grid, "sweep.grid", "an array of tables ([[sweep.grid]])");
      for (std::size_t i = 0; i < list.size(); ++i) {
        spec.axes.push_back(readAxis(spec.file, list[i], "sweep.grid[" + std::to_string(i) + "]"));
      }
    }
    if (const TomlValue* pivots = member(sweep, "pivot")) {
      const auto& list =
          arrayOf(spec.file, *pivots, "sweep.pivot", "an array of tables ([[sweep.pivot]])");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string p = "sweep.pivot[" + std::to_string(i) + "]";
        if (!list[i].is_table())
          throw Error(where(spec.file, list[i]) + "key '" + p + "': expected a table");
        checkKnown(spec.file, list[i], p, {"metric", "rows", "columns", "controller"});
        SweepPivot pivot;
        auto required = [&](const char* k) {
          const TomlValue* v = member(list[i], k);
          if (v == nullptr) {
            throw Error(where(spec.file, list[i]) + "missing key '" + p + "." + k +
                        "' (expected a string)");
          }
          return stringOf(spec.file, *v, p + "." + k);
        };
        pivot.metric = required("metric");
        pivot.rows = required("rows");
        pivot.columns = required("columns");
        if (const TomlValue* c = member(list[i], "controller")) {
          pivot.controller = stringOf(spec.file, *c, p + ".controller");
        }
        spec.pivots.push_back(pivot);
      }
    }
  }
  for (const std::string& argument : set_arguments) {
    const Override parsed = parseOverride(argument);
    const std::string& key = parsed.key;
    const std::vector<std::string>& items = parsed.values;
    // The command line wins over the file: a key the file sweeps on an axis of its own takes the
    // command line's value(s) instead.
    const auto swept = std::find_if(spec.axes.begin(), spec.axes.end(), [&](const SweepAxis& a) {
      return std::find(a.keys.begin(), a.keys.end(), key) != a.keys.end();
    });
    if (swept != spec.axes.end()) {
      if (swept->keys.size() != 1 || !swept->labels.empty()) {
        throw Error("--set " + argument + ": '" + key + "' is swept together with other keys (" +
                    swept->where + "); set the whole axis in the file instead");
      }
      if (items.size() == 1) {
        spec.axes.erase(swept);
      } else {
        swept->values.clear();
        for (const auto& item : items)
          swept->values.push_back({{key, parseCommandLineValue(item)}});
        swept->where = "--set " + argument + ": ";
        continue;
      }
    }
    try {
      if (items.size() == 1) {
        setConfigValue(spec.base, key, parseCommandLineValue(items[0]));
        continue;
      }
      checkConfigKey(key);
    } catch (const Error& e) {
      throw Error("--set " + argument + ": " + e.what());
    }
    SweepAxis axis;
    axis.where = "--set " + argument + ": ";
    axis.keys.push_back(key);
    for (const auto& item : items) axis.values.push_back({{key, parseCommandLineValue(item)}});
    spec.axes.push_back(std::move(axis));
  }
  spec.checkSize();
  checkAxes(spec);
  return spec;
}

void addZipAxis(SweepSpec& spec, const std::string& argument) {
  const std::string at = "--zip " + argument + ": ";
  const auto eq = argument.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == argument.size()) {
    throw Error(at +
                "expected KEY1,KEY2,...=V1a:V2a:...,V1b:V2b:... (one value per key, "
                "separated by ':', for each point)");
  }
  SweepAxis axis;
  axis.where = at;
  for (const auto& key : splitCommandLineList(argument.substr(0, eq), ',')) {
    if (key.empty()) throw Error(at + "an empty key");
    try {
      checkConfigKey(key);
    } catch (const Error& e) {
      throw Error(at + e.what());
    }
    axis.keys.push_back(key);
  }
  if (axis.keys.size() < 2) {
    throw Error(at + "expected two or more keys (one key: --set " + axis.keys[0] + "=V1,V2,...)");
  }
  for (const auto& item : splitCommandLineList(argument.substr(eq + 1))) {
    const auto parts = splitCommandLineList(item, ':');
    if (parts.size() != axis.keys.size()) {
      throw Error(at + "value '" + item + "': expected " + std::to_string(axis.keys.size()) +
                  " values separated by ':', one per key, got " + std::to_string(parts.size()));
    }
    std::vector<std::pair<std::string, TomlValue>> value;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (parts[k].empty()) throw Error(at + "value '" + item + "': an empty value");
      value.emplace_back(axis.keys[k], parseCommandLineValue(parts[k]));
    }
    axis.values.push_back(std::move(value));
  }
  spec.axes.push_back(std::move(axis));
  spec.zip_arguments.push_back(argument);
  spec.checkSize();
  checkAxes(spec);
}

SweepPivot parsePivot(const std::string& argument) {
  const std::string at = "--pivot " + argument + ": ";
  std::string text = argument;
  SweepPivot pivot;
  const auto by = splitCommandLineList(text, '@');
  if (by.size() > 2) throw Error(at + "expected one '@CONTROLLER' at most");
  if (by.size() == 2) {
    if (by[1].empty()) throw Error(at + "expected a controller name after '@'");
    pivot.controller = by[1];
    text = by[0];
  }
  const auto fields = splitCommandLineList(text, ':');
  if (fields.size() != 3 || fields[0].empty() || fields[1].empty() || fields[2].empty()) {
    throw Error(at +
                "expected METRIC:ROWS:COLUMNS or METRIC:ROWS:COLUMNS@CONTROLLER (a metric "
                "key and two swept parameters)");
  }
  pivot.metric = fields[0];
  pivot.rows = fields[1];
  pivot.columns = fields[2];
  return pivot;
}

void addPivotArgument(SweepSpec& spec, const std::string& argument) {
  spec.pivots.push_back(parsePivot(argument));
  spec.pivot_arguments.push_back(argument);
}

void selectControllers(TomlValue& config, const std::vector<std::string>& only) {
  if (only.empty() || !config.is_table()) return;
  auto& root = config.as_table();
  const auto it = root.find("controllers");
  std::vector<std::string> names;
  TomlValue::array_type kept;
  if (it != root.end() && it->second.is_array()) {
    for (const auto& c : it->second.as_array()) {
      std::string name;
      if (c.is_table()) {
        const auto n = c.as_table().find("name");
        if (n != c.as_table().end() && n->second.is_string()) name = n->second.as_string().str;
      }
      names.push_back(name);
      if (std::find(only.begin(), only.end(), name) != only.end()) kept.push_back(c);
    }
  }
  for (const auto& name : only) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw Error("--only " + name + ": no controller of that name (controllers: " + joined(names) +
                  ")");
    }
  }
  it->second = TomlValue(std::move(kept));
  // A baseline among the controllers left out goes with them (its relative table needs it).
  const auto table = root.find("table");
  if (table != root.end() && table->second.is_table()) {
    auto& t = table->second.as_table();
    const auto baseline = t.find("baseline");
    if (baseline != t.end() && baseline->second.is_string() &&
        std::find(only.begin(), only.end(), baseline->second.as_string().str) == only.end()) {
      t.erase(baseline);
    }
  }
}

namespace {

void checkAxes(const SweepSpec& spec) {
  // Every key and column once.
  std::set<std::string> keys;
  std::set<std::string> columns;
  for (const auto& axis : spec.axes) {
    for (const auto& k : axis.keys) {
      if (!keys.insert(k).second) throw Error(axis.where + "sweep key '" + k + "' is swept twice");
    }
    for (const auto& c : axis.columns()) {
      if (!columns.insert(c).second || c == kRepetitionKey || c == "point" || c == "controller" ||
          c == "shared_from") {
        throw Error(axis.where + "sweep column '" + c +
                    "' is used twice (or is one of point, controller, shared_from, repetition)");
      }
    }
  }
}

}  // namespace

std::string formatToml(const TomlValue& config) { return toml::format(config, 100); }

std::string pointId(const TomlValue& config, int repetition, const std::string& revision) {
  nlohmann::json canonical = tomlToJson(config);  // std::map objects: sorted keys
  if (canonical.contains("experiment") && canonical["experiment"].is_object()) {
    canonical["experiment"].erase("output");
  }
  // Plug-ins enter by their SHA-256 (in `revision`: plugin_loader.hpp's provenance), not their
  // paths: a plug-in moved or built in another folder is the same code.
  canonical.erase("plugins");
  const std::string text = "octane sweep point\nrevision " + revision + "\nrepetition " +
                           std::to_string(repetition) + "\n" + canonical.dump();
  return sweep_folder::sha256Hex(text).substr(0, 16);
}

namespace {

/// The run identities of every controller of `config` (runId), the experiment converted once.
std::vector<std::string> runIds(const TomlValue& config, int repetition,
                                const std::string& revision) {
  nlohmann::json canonical = tomlToJson(config);  // std::map objects: sorted keys
  if (!canonical.is_object()) return {};
  const auto found = canonical.find("controllers");
  if (found == canonical.end() || !found->is_array()) return {};
  const nlohmann::json controllers = *found;
  // Without the tables that do not change a run; each controller's own table is added below.
  canonical.erase("controllers");
  canonical.erase("table");
  canonical.erase("plugins");  // by their SHA-256, in `revision` (as in pointId)
  if (canonical.contains("experiment") && canonical["experiment"].is_object()) {
    canonical["experiment"].erase("output");
  }
  std::string common = "octane sweep run\nrevision ";
  common.append(revision).append("\nrepetition ").append(std::to_string(repetition));
  common.append("\n").append(canonical.dump()).append("\ncontroller ");
  std::vector<std::string> ids;
  for (const auto& c : controllers) {
    ids.push_back(sweep_folder::sha256Hex(common + c.dump()).substr(0, 16));
  }
  return ids;
}

}  // namespace

std::string runId(const TomlValue& config, std::size_t controller, int repetition,
                  const std::string& revision) {
  const std::vector<std::string> ids = runIds(config, repetition, revision);
  return controller < ids.size() ? ids[controller] : "";
}

namespace {

nlohmann::ordered_json parameterJson(const TomlValue& v) {
  const nlohmann::json j = tomlToJson(v);
  return nlohmann::ordered_json::parse(j.dump());
}

}  // namespace

std::vector<SweepPoint> expandSweep(const SweepSpec& spec, const std::string& revision) {
  spec.checkSize();  // before anything is allocated
  std::vector<SweepPoint> out;
  const std::size_t total = spec.size();
  out.reserve(total);
  std::vector<std::size_t> choice(spec.axes.size(), 0);
  std::map<std::string, std::size_t> owners;  // run id -> the first point with it
  for (std::size_t n = 0; n < total; ++n) {
    // Mixed radix, repetitions fastest, the last axis next.
    std::size_t rest = n;
    const int repetition = static_cast<int>(rest % static_cast<std::size_t>(spec.repetitions));
    rest /= static_cast<std::size_t>(spec.repetitions);
    for (std::size_t a = spec.axes.size(); a-- > 0;) {
      choice[a] = rest % spec.axes[a].values.size();
      rest /= spec.axes[a].values.size();
    }
    SweepPoint p;
    p.index = n;
    p.repetition = repetition;
    p.config = spec.base;
    p.parameters = nlohmann::ordered_json::object();
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const SweepAxis& axis = spec.axes[a];
      for (const auto& [key, value] : axis.values[choice[a]]) {
        try {
          setConfigValue(p.config, key, value);
        } catch (const Error& e) {
          throw Error(axis.where + "sweep " + e.what());
        }
      }
      if (!axis.name.empty()) {
        p.parameters[axis.name] = axis.labels.empty()
                                      ? parameterJson(axis.values[choice[a]][0].second)
                                      : nlohmann::ordered_json(axis.labels[choice[a]]);
      } else {
        for (const auto& key : axis.keys) {
          const auto& vals = axis.values[choice[a]];
          const auto it = std::find_if(vals.begin(), vals.end(),
                                       [&](const auto& kv) { return kv.first == key; });
          p.parameters[key] =
              it == vals.end() ? nlohmann::ordered_json(nullptr) : parameterJson(it->second);
        }
      }
    }
    if (spec.repetitions > 1) p.parameters[kRepetitionKey] = repetition;
    p.sweep_id = pointId(p.config, repetition, revision);
    selectControllers(p.config, spec.only);
    if (spec.only.empty()) {
      p.id = p.sweep_id;
    } else {
      // The point of the whole sweep with fewer controllers: points that differ only in the
      // controllers left out stay distinct.
      std::string text = "octane sweep point --only\n";
      text += p.sweep_id;
      for (const auto& name : spec.only) text.append("\n").append(name);
      p.id = sweep_folder::sha256Hex(text).substr(0, 16);
    }
    // The runs: each owned by the first point that has it.
    const auto& root = p.config.as_table();
    const auto controllers = root.find("controllers");
    const std::vector<std::string> ids = runIds(p.config, repetition, revision);
    for (std::size_t c = 0; c < ids.size(); ++c) {
      const TomlValue& table = controllers->second.as_array()[c];
      SweepPointRun run;
      if (table.is_table()) {
        const auto name = table.as_table().find("name");
        if (name != table.as_table().end() && name->second.is_string())
          run.controller = name->second.as_string().str;
      }
      run.id = ids[c];
      run.owner = owners.emplace(run.id, n).first->second;
      p.runs.push_back(std::move(run));
    }
    out.push_back(std::move(p));
  }
  return out;
}

void checkPivot(const SweepPivot& p, const std::vector<std::string>& parameters,
                const std::vector<std::string>& controllers,
                const std::vector<std::string>& metrics, const std::string& at) {
  for (const std::string* key : {&p.rows, &p.columns}) {
    if (std::find(parameters.begin(), parameters.end(), *key) == parameters.end()) {
      throw Error(at + "'" + *key +
                  "' is not a swept parameter (expected one of: " + joined(parameters) + ")");
    }
  }
  if (p.rows == p.columns) throw Error(at + "rows and columns are the same parameter");
  for (const auto& q : parameters) {
    if (q != p.rows && q != p.columns && q != kRepetitionKey) {
      throw Error(at + "parameter '" + q +
                  "' would vary inside a cell (expected rows and columns "
                  "to cover every swept parameter except the repetition)");
    }
  }
  if (std::find(metrics.begin(), metrics.end(), p.metric) == metrics.end()) {
    throw Error(at + "metric '" + p.metric +
                "' is not a table column (expected one of [table] columns: " + joined(metrics) +
                ")");
  }
  if (p.controller.empty()
          ? controllers.size() != 1
          : std::find(controllers.begin(), controllers.end(), p.controller) == controllers.end()) {
    throw Error(at + "expected controller = one of: " + joined(controllers));
  }
}

void validateSweep(const SweepSpec& spec, const ExperimentRegistry& registry) {
  auto load = [&](TomlValue config) {
    selectControllers(config, spec.only);
    return loadExperiment(config, spec.source, registry);
  };
  // The base point (every axis at its first value) first, then each value of each axis.
  TomlValue first = spec.base;
  for (const auto& axis : spec.axes) {
    for (const auto& [key, value] : axis.values[0]) {
      try {
        setConfigValue(first, key, value);
      } catch (const Error& e) {
        throw Error(axis.where + "sweep " + e.what());
      }
    }
  }
  {
    TomlValue selected = first;
    selectControllers(selected, spec.only);  // an unknown --only name first, with the names
  }
  Experiment base = [&] {
    try {
      return load(first);
    } catch (const Error& e) {
      if (spec.axes.empty()) throw;
      throw Error(std::string(e.what()) + " (at the sweep's first point)");
    }
  }();
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const SweepAxis& axis = spec.axes[a];
    for (std::size_t v = 1; v < axis.values.size(); ++v) {
      TomlValue config = first;
      std::string what;
      for (const auto& [key, value] : axis.values[v]) {
        setConfigValue(config, key, value);
        what += (what.empty() ? "" : ", ") + key + " = " + valueText(value);
      }
      try {
        load(config);
      } catch (const Error& e) {
        throw Error(axis.where + "sweep key " + what + ": " + e.what());
      }
    }
  }
  const std::vector<std::string> parameters = spec.parameters();
  std::vector<std::string> controllers;
  for (const auto& c : base.controllers) controllers.push_back(c->name());
  for (std::size_t i = 0; i < spec.pivots.size(); ++i) {
    const SweepPivot& p = spec.pivots[i];
    // The file's pivots come first, then the command line's.
    const std::size_t from_file = spec.pivots.size() - spec.pivot_arguments.size();
    const std::string at = i < from_file ? spec.file + ": [[sweep.pivot]] " + p.metric + ": "
                                         : "--pivot " + spec.pivot_arguments[i - from_file] + ": ";
    checkPivot(p, parameters, controllers, base.table_columns, at);
  }
}

std::filesystem::path defaultSweepOutput(const SweepSpec& spec) {
  const nlohmann::json j = tomlToJson(spec.base);
  const auto& e = j.at("experiment");
  return std::filesystem::path(e.value("output", "results")) / e.value("name", "sweep");
}

}  // namespace octane::experiments
