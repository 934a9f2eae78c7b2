#include "octane/experiments/batch/sweep_merge.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/comparison_table.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/recorder.hpp"
#include "sweep_folder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;
using sweep_folder::Json;
using sweep_folder::manifest;
using sweep_folder::PointState;
using sweep_folder::readJson;
using sweep_folder::scanPoint;
using sweep_folder::writeJsonAtomically;

namespace {

std::string cellText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();
}

double parseNumber(const std::string& s) {
  if (s.empty() || s == "n/a") return NAN;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? NAN : x;
}

std::string shortNumber(double x, int digits = 4) {
  if (std::isnan(x)) return "n/a";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
  return buffer;
}

struct Row {
  std::size_t point;  // index into the manifest's points
  std::string controller;
  std::string shared_from;                 // the point whose run it is; "" for the point's own
  std::map<std::string, std::string> row;  // the point's columns: metric values as written
  std::vector<std::string> cells;          // per Tables::metrics (full precision)
};

struct Tables {
  std::vector<std::string> metrics;
  std::map<std::string, std::string> units;
  std::vector<Row> rows;
  std::map<std::size_t, std::string> baselines;  // per point with a [table] baseline
  std::vector<std::string> failed_runs;          // "point <id>: <controller>: <how>"
};

std::string columnHeader(const std::string& key, const std::map<std::string, std::string>& units) {
  const auto it = units.find(key);
  return it == units.end() || it->second.empty() ? key : key + " [" + it->second + "]";
}

std::string markdownTable(const std::vector<std::string>& head,
                          const std::vector<std::vector<std::string>>& body) {
  auto escape = [](std::string s) {
    std::string out;
    for (char c : s) {
      if (c == '|') out += '\\';
      out += c;
    }
    return out;
  };
  std::string out = "|";
  for (const auto& h : head) {
    out += ' ';
    out += escape(h);
    out += " |";
  }
  out += "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : body) {
    out += "|";
    for (const auto& c : r) {
      out += ' ';
      out += escape(c);
      out += " |";
    }
    out += "\n";
  }
  return out;
}

/// "key [unit]" in LaTeX: the key escaped, the unit typeset as a unit (us as a microsecond).
std::string latexHeader(const std::string& text) {
  const auto open = text.rfind(" [");
  if (open == std::string::npos || text.empty() || text.back() != ']') return escapeLatex(text);
  return escapeLatex(text.substr(0, open)) + " [" +
         latexUnit(text.substr(open + 2, text.size() - open - 3)) + "]";
}

std::string latexTable(const std::vector<std::string>& head,
                       const std::vector<std::vector<std::string>>& body,
                       std::size_t text_columns) {
  std::string out = "\\begin{tabular}{" + std::string(text_columns, 'l') +
                    std::string(head.size() - text_columns, 'r') + "}\n\\toprule\n";
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i > 0) out += " & ";
    out += latexHeader(head[i]);
  }
  out += " \\\\\n\\midrule\n";
  for (const auto& r : body) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i > 0) out += " & ";
      out += r[i];
    }
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  return out;
}

std::string csvLine(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += csvField(fields[i]);
  }
  out += '\n';
  return out;
}

bool isTiming(const std::string& key) { return key.rfind("compute_", 0) == 0; }

}  // namespace

namespace {

double median(const std::vector<double>& v) { return v.empty() ? NAN : quantile(v, 0.5); }

/// A point's runs.csv: controller -> metric key -> value as written (full precision).
using RunValues = std::map<std::string, std::map<std::string, std::string>>;

RunValues readRunValues(const fs::path& folder) {
  const fs::path file = folder / sweep_folder::kRunsFile;
  const auto csv = parseCsv(readTextFile(file));
  if (csv.empty()) throw Error(file.string() + ": missing or empty");
  RunValues out;
  for (std::size_t r = 1; r < csv.size(); ++r) {
    if (csv[r].empty()) continue;
    auto& values = out[csv[r][0]];
    for (std::size_t c = 1; c < csv[0].size() && c < csv[r].size(); ++c)
      values[csv[0][c]] = csv[r][c];
  }
  return out;
}

/// One row per controller of every complete point, each from the runs.csv of the point that
/// holds its run (the point itself, or the one it is shared from), with the metrics' units.
Tables readTables(const fs::path& dir, const Json& points, const std::vector<PointState>& states,
                  const sweep_folder::StateOf& state_of) {
  Tables t;
  bool have_units = false;
  std::map<std::string, RunValues> values;  // per holding point
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (states[i].status != "complete") continue;
    const std::string id = points[i]["id"].get<std::string>();
    const Json& record = states[i].record;
    const auto columns = record.value("columns", std::vector<std::string>{});
    // Every row of the point or none (a source that is not complete).
    std::vector<sweep_folder::RunSource> sources;
    for (const auto& run : record["runs"]) {
      sources.push_back(sweep_folder::findRun(id, record, run, state_of));
      if (sources.back().status != "complete") break;
    }
    if (!sources.empty() && sources.back().status != "complete") continue;
    if (!record.value("baseline", "").empty()) t.baselines[i] = record.value("baseline", "");
    for (const auto& c : columns) {
      if (std::find(t.metrics.begin(), t.metrics.end(), c) == t.metrics.end())
        t.metrics.push_back(c);
    }
    for (std::size_t r = 0; r < sources.size(); ++r) {
      const Json& run = record["runs"][r];
      const sweep_folder::RunSource& source = sources[r];
      const std::string controller = run.value("controller", "");
      const fs::path holder = dir / "points" / source.point;
      auto it = values.find(source.point);
      if (it == values.end()) it = values.emplace(source.point, readRunValues(holder)).first;
      const auto found = it->second.find(controller);
      if (found == it->second.end()) {
        throw Error((holder / sweep_folder::kRunsFile).string() + ": no row for '" + controller +
                    "'");
      }
      // A failed run (ended early, or no sample succeeded) is a result, but the sweep says so.
      for (const char* how : {"plant_failed", "controller_failed", "failed_every_sample"}) {
        const auto v = found->second.find(how);
        if (v != found->second.end() && v->second == "1") {
          std::string what = "point ";
          what += id;
          what += ": ";
          what += controller;
          what += ": ";
          what += how;
          t.failed_runs.push_back(std::move(what));
        }
      }
      Row row{i, controller, source.point == id ? "" : source.point, {}, {}};
      for (const auto& c : columns) {
        const auto v = found->second.find(c);
        row.row[c] = v == found->second.end() ? "n/a" : v->second;
      }
      t.rows.push_back(std::move(row));
      if (!have_units) {
        // Units from the first run's metadata.
        const fs::path meta = holder / source.record->value("results", "") /
                              fileSafeName(controller) / "metadata.json";
        if (fs::exists(meta)) {
          const Json j = readJson(meta);
          if (j.contains("metrics") && j["metrics"].is_object()) {
            for (const auto& [k, v] : j["metrics"].items()) t.units[k] = v.value("unit", "");
          }
          have_units = true;
        }
      }
    }
  }
  for (auto& row : t.rows) {
    for (const auto& k : t.metrics) {
      const auto v = row.row.find(k);
      row.cells.push_back(v == row.row.end() ? "" : v->second);
    }
  }
  return t;
}

/// The rows of the points with a [table] baseline divided by their point's baseline row (which
/// may be shared from another point), as comparison_relative.csv divides them; the others empty.
Tables relativeTables(const Tables& t) {
  Tables r = t;
  r.units.clear();
  for (auto& row : r.rows) {
    const auto baseline = t.baselines.find(row.point);
    const Row* base = nullptr;
    if (baseline != t.baselines.end()) {
      for (const auto& b : t.rows) {
        if (b.point == row.point && b.controller == baseline->second) base = &b;
      }
    }
    for (std::size_t k = 0; k < row.cells.size(); ++k) {
      if (base == nullptr || row.cells[k].empty()) {
        row.cells[k] = "";
        continue;
      }
      const double v = parseNumber(row.cells[k]);
      const double b = parseNumber(base->cells[k]);
      const double ratio = b != 0.0 ? v / b : (v == 0.0 ? 1.0 : NAN);
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "%.17g", ratio);
      row.cells[k] = std::isnan(ratio) ? "n/a" : buffer;
    }
  }
  return r;
}

/// table.*: one row per (point, controller).
void writePointTable(const fs::path& dir, const std::string& name, const Json& points,
                     const std::vector<std::string>& parameters, const Tables& t) {
  std::vector<std::string> head = {"point"};
  head.insert(head.end(), parameters.begin(), parameters.end());
  head.emplace_back("controller");
  head.emplace_back("shared_from");
  std::string csv = csvLine([&] {
    std::vector<std::string> h = head;
    h.insert(h.end(), t.metrics.begin(), t.metrics.end());
    return h;
  }());
  std::vector<std::vector<std::string>> md;
  std::vector<std::vector<std::string>> tex;
  for (const auto& row : t.rows) {
    const Json& p = points[row.point];
    std::vector<std::string> fields = {p["id"].get<std::string>()};
    for (const auto& k : parameters)
      fields.push_back(p["parameters"].contains(k) ? cellText(p["parameters"][k]) : "");
    fields.push_back(row.controller);
    fields.push_back(row.shared_from);
    std::vector<std::string> m = fields;
    std::vector<std::string> l;
    for (const auto& f : fields) l.push_back(escapeLatex(f));
    for (const auto& c : row.cells) {
      fields.push_back(c);
      m.push_back(shortNumber(parseNumber(c)));
      l.push_back(latexNumber(parseNumber(c)));
    }
    csv += csvLine(fields);
    md.push_back(m);
    tex.push_back(l);
  }
  std::vector<std::string> pretty = head;
  for (const auto& k : t.metrics) pretty.push_back(columnHeader(k, t.units));
  writeFileAtomically(dir / (name + ".csv"), csv);
  writeFileAtomically(dir / (name + ".md"), markdownTable(pretty, md));
  writeFileAtomically(dir / (name + ".tex"), latexTable(pretty, tex, head.size()));
}

/// summary.*: the repetitions of each (parameters, controller) aggregated.
void writeSummary(const fs::path& dir, const Json& header, const Json& points,
                  const std::vector<std::string>& parameters, const Tables& t) {
  const bool repeated = header.contains("repetition") && header["repetition"].is_string();
  std::vector<std::string> grouping;
  for (const auto& k : parameters) {
    if (!repeated || k != header["repetition"].get<std::string>()) grouping.push_back(k);
  }
  struct Group {
    std::vector<std::string> key;
    std::string controller;
    std::vector<std::vector<double>> values;  // per metric
  };
  std::vector<Group> groups;
  for (const auto& row : t.rows) {
    const Json& p = points[row.point];
    std::vector<std::string> key;
    for (const auto& k : grouping)
      key.push_back(p["parameters"].contains(k) ? cellText(p["parameters"][k]) : "");
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.key == key && g.controller == row.controller;
    });
    if (it == groups.end()) {
      groups.push_back({key, row.controller, std::vector<std::vector<double>>(t.metrics.size())});
      it = groups.end() - 1;
    }
    for (std::size_t k = 0; k < t.metrics.size(); ++k) {
      const double x = parseNumber(row.cells[k]);
      if (!std::isnan(x)) it->values[k].push_back(x);
    }
  }
  if (!repeated) return;
  {
    std::vector<std::string> head = grouping;
    head.emplace_back("controller");
    head.emplace_back("repetitions");
    std::vector<std::string> keys;
    for (const auto& k : t.metrics) {
      keys.push_back(k);
      if (isTiming(k)) {
        keys.push_back(k + ".p99");
        keys.push_back(k + ".spread");
      }
    }
    std::vector<std::string> csv_head = head;
    csv_head.insert(csv_head.end(), keys.begin(), keys.end());
    std::string csv = csvLine(csv_head);
    std::vector<std::vector<std::string>> md;
    std::vector<std::vector<std::string>> tex;
    for (const auto& g : groups) {
      std::vector<std::string> fields = g.key;
      fields.push_back(g.controller);
      std::size_t n = 0;
      for (const auto& v : g.values) n = std::max(n, v.size());
      fields.push_back(std::to_string(n));
      std::vector<std::string> m = fields;
      std::vector<std::string> l;
      for (const auto& f : fields) l.push_back(escapeLatex(f));
      for (std::size_t k = 0; k < t.metrics.size(); ++k) {
        std::vector<double> values = {median(g.values[k])};
        if (isTiming(t.metrics[k])) {
          const auto& v = g.values[k];
          values.push_back(v.empty() ? NAN : quantile(v, 0.99));
          values.push_back(v.empty() ? NAN
                                     : *std::max_element(v.begin(), v.end()) -
                                           *std::min_element(v.begin(), v.end()));
        }
        for (double x : values) {
          char buffer[40];
          std::snprintf(buffer, sizeof buffer, "%.17g", x);
          fields.push_back(std::isnan(x) ? "" : buffer);
          m.push_back(shortNumber(x));
          l.push_back(latexNumber(x));
        }
      }
      csv += csvLine(fields);
      md.push_back(m);
      tex.push_back(l);
    }
    std::vector<std::string> pretty = head;
    for (const auto& k : keys) {
      const auto dot = k.rfind('.');
      const bool derived = isTiming(k) && dot != std::string::npos &&
                           (k.substr(dot) == ".p99" || k.substr(dot) == ".spread");
      // Appended, not a chain of operator+: g++ 12 warns falsely (-Wrestrict) on that here.
      std::string label = columnHeader(derived ? k.substr(0, dot) : k, t.units);
      if (derived) label.append(" ").append(k.substr(dot + 1));
      pretty.push_back(std::move(label));
    }
    writeFileAtomically(dir / "summary.csv", csv);
    writeFileAtomically(dir / "summary.md", markdownTable(pretty, md));
    writeFileAtomically(dir / "summary.tex", latexTable(pretty, tex, head.size()));
  }
}

/// pivot_<metric>.*: each [[sweep.pivot]].
void writePivots(const fs::path& dir, const Json& header, const Json& points, const Tables& t) {
  std::set<std::string> used;
  for (const auto& pivot : header.value("pivots", Json::array())) {
    const std::string metric = pivot.value("metric", "");
    const std::string rows = pivot.value("rows", "");
    const std::string cols = pivot.value("columns", "");
    std::string controller = pivot.value("controller", "");
    const auto mk = std::find(t.metrics.begin(), t.metrics.end(), metric);
    if (mk == t.metrics.end()) continue;  // no complete point yet
    const std::size_t m = static_cast<std::size_t>(mk - t.metrics.begin());
    std::vector<std::string> row_values;
    std::vector<std::string> col_values;
    for (const auto& p : points) {
      const std::string r = cellText(p["parameters"].value(rows, Json(nullptr)));
      const std::string c = cellText(p["parameters"].value(cols, Json(nullptr)));
      if (std::find(row_values.begin(), row_values.end(), r) == row_values.end())
        row_values.push_back(r);
      if (std::find(col_values.begin(), col_values.end(), c) == col_values.end())
        col_values.push_back(c);
    }
    std::map<std::pair<std::string, std::string>, std::vector<double>> cells;
    for (const auto& row : t.rows) {
      if (!controller.empty() && row.controller != controller) continue;
      const Json& p = points[row.point]["parameters"];
      const double x = parseNumber(row.cells[m]);
      if (!std::isnan(x))
        cells[{cellText(p.value(rows, Json(nullptr))), cellText(p.value(cols, Json(nullptr)))}]
            .push_back(x);
    }
    std::vector<TableColumn> columns;
    const std::string unit = t.units.count(metric) ? t.units.at(metric) : "";
    for (const auto& c : col_values) columns.push_back({c, cols + " = " + c, unit});
    ComparisonTable table(columns, rows);
    for (const auto& r : row_values) {
      std::vector<double> values;
      for (const auto& c : col_values) {
        const auto it = cells.find({r, c});
        values.push_back(it == cells.end() ? NAN : median(it->second));
      }
      table.addRow(r, values);
    }
    std::string base = "pivot_" + fileSafeName(metric);
    for (int k = 2; used.count(base) > 0; ++k)
      base = "pivot_" + fileSafeName(metric) + "_" + std::to_string(k);
    used.insert(base);
    const std::string title = metric + (controller.empty() ? "" : " (" + controller + ")") +
                              " by " + rows + " (rows) and " + cols + " (columns)";
    writeFileAtomically(dir / (base + ".md"), "**" + title + "**\n\n" + table.markdown());
    writeFileAtomically(dir / (base + ".csv"), table.csv());
    writeFileAtomically(dir / (base + ".tex"), "% " + title + "\n" + table.latex());
  }
}

/// DIR/sweep.json, checked to be a sweep manifest.
Json readManifest(const fs::path& dir) {
  const fs::path manifest_path = dir / "sweep.json";
  if (!fs::exists(manifest_path)) {
    throw Error(dir.string() + ": no sweep.json (expected the output folder of `octane sweep`)");
  }
  Json old = readJson(manifest_path);
  if (old.value("format", "") != "octane-sweep-1" || !old.contains("points") ||
      !old["points"].is_array()) {
    throw Error(manifest_path.string() +
                ": expected an octane sweep manifest (format octane-sweep-1)");
  }
  for (const auto& p : old["points"]) {
    if (!p.is_object() || !p.contains("id") || !p["id"].is_string() ||
        !pathComponentProblem(p["id"].get<std::string>()).empty()) {
      throw Error(manifest_path.string() + ": expected every point to have an id");
    }
  }
  return old;
}

/// The point ids of a manifest, in order: what makes two folders the same sweep (an id hashes
/// the point's resolved experiment and the build's revision).
std::vector<std::string> pointIds(const Json& m) {
  std::vector<std::string> ids;
  for (const auto& p : m["points"]) ids.push_back(p["id"].get<std::string>());
  return ids;
}

/// Copies `from` to `to` beside it first and renames it, so that `to` appears complete or not
/// at all.
void copyAside(const fs::path& from, const fs::path& to) {
  const fs::path partial = to.parent_path() / (".partial-merge-" + to.filename().string() + "-" +
                                               std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(partial);
  fs::create_directories(to.parent_path());
  fs::copy(from, partial, fs::copy_options::recursive);
  std::error_code ec;
  fs::rename(partial, to, ec);
  if (ec) {
    fs::remove_all(partial, ec);
    if (!fs::exists(to))
      throw Error("cannot copy '" + from.string() + "' to '" + to.string() + "'");
  }
}

/// A sweep folder as its points say it is: the manifest's header and point list (sweep.json), each
/// point's state scanned with its files checked and its shared runs resolved, and the counts.
struct ScannedSweep {
  fs::path dir;
  Json header;
  Json points;
  std::vector<PointState> states;
  std::map<std::string, PointState> outside;  // points outside the sweep runs are shared from
  std::map<std::string, std::size_t> index;   // id -> its point
  SweepCounts counts;

  const PointState& outsideState(const std::string& id) {
    auto it = outside.find(id);
    if (it == outside.end()) it = outside.emplace(id, scanPoint(dir, id)).first;
    return it->second;
  }
  sweep_folder::StateOf stateOf() {
    return [this](const std::string& id) -> const PointState& {
      const auto it = index.find(id);
      return it == index.end() ? outsideState(id) : states[it->second];
    };
  }
};

ScannedSweep scanSweep(const fs::path& dir) {
  const Json old = readManifest(dir);
  ScannedSweep scan;
  scan.dir = dir;
  scan.header = old;
  scan.header.erase("points");
  scan.header.erase("counts");
  scan.points = old["points"];
  scan.states.reserve(scan.points.size());
  std::vector<std::string> ids;
  for (const auto& p : scan.points) {
    ids.push_back(p.value("id", ""));
    scan.index.emplace(ids.back(), ids.size() - 1);
    scan.states.push_back(scanPoint(dir, ids.back()));
  }
  sweep_folder::resolveShared(
      ids, scan.states,
      [&scan](const std::string& id) -> const PointState& { return scan.outsideState(id); });
  SweepCounts& c = scan.counts;
  c.total = scan.points.size();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const PointState& s = scan.states[i];
    c.complete += s.status == "complete";
    c.failed += s.status == "failed";
    if (s.status == "damaged") {
      ++c.damaged;
      c.problems.push_back("point " + ids[i] + ": " + s.problem);
    }
  }
  c.pending = c.total - c.complete - c.failed - c.damaged;
  const Json m = manifest(scan.header, scan.points, scan.states);
  c.runs = m["counts"]["runs"].get<std::size_t>();
  c.shared = m["counts"]["shared"].get<std::size_t>();
  return scan;
}

/// The points whose runs the complete points of `dir` (among `ids`) share.
std::set<std::string> sharedSources(const fs::path& dir, const std::set<std::string>& ids) {
  std::set<std::string> out;
  for (const auto& id : ids) {
    const PointState s = scanPoint(dir, id, sweep_folder::Check::Sizes);
    if (s.own != "complete") continue;
    for (const auto& r : s.record["runs"]) {
      const std::string from = r.value("from", "");
      if (from != id && pathComponentProblem(from).empty()) out.insert(from);
    }
  }
  return out;
}

/// Copies point `id` from `from` (complete there) over a missing or damaged one in `output`.
void copyPoint(const fs::path& from, const fs::path& output, const std::string& id) {
  std::error_code ec;
  if (fs::exists(output / "points" / id)) {
    // Replaced by the complete copy: renamed away first, never half there.
    const fs::path aside = output / "points" / (".damaged-merge-" + id);
    fs::rename(output / "points" / id, aside, ec);
    fs::remove_all(aside, ec);
  }
  copyAside(from / "points" / id, output / "points" / id);
  fs::remove(output / "failed" / (id + ".json"), ec);
  fs::remove(output / "failed" / (id + ".log"), ec);
}

}  // namespace

SweepCounts mergeSweeps(const std::vector<fs::path>& dirs, const fs::path& output,
                        const std::vector<SweepPivot>& pivots) {
  if (dirs.empty()) throw Error("sweep merge: expected at least one sweep folder");
  sweep_folder::checkWritableFolder(output);
  std::vector<fs::path> sources = dirs;
  if (fs::exists(output / "sweep.json")) sources.push_back(output);
  const Json first = readManifest(sources[0]);
  const std::vector<std::string> ids = pointIds(first);
  for (std::size_t s = 1; s < sources.size(); ++s) {
    if (pointIds(readManifest(sources[s])) != ids) {
      throw Error(sources[s].string() + " and " + sources[0].string() +
                  " are folders of different sweeps (their points differ: another file, "
                  "--set or build); merge only the shards of one sweep");
    }
  }
  std::error_code ec;
  for (const auto& dir : dirs) {
    if (fs::equivalent(dir, output, ec)) continue;
    for (const auto& id : ids) {
      const PointState have = scanPoint(output, id);
      if (have.status == "complete") continue;
      const PointState theirs = scanPoint(dir, id);
      if (theirs.status == "complete") {
        copyPoint(dir, output, id);
      } else if (theirs.status == "failed" && have.status == "pending") {
        fs::create_directories(output / "failed");
        for (const char* ext : {".json", ".log"}) {
          const fs::path f = dir / "failed" / (id + ext);
          if (fs::exists(f)) writeFileAtomically(output / "failed" / (id + ext), readTextFile(f));
        }
      }
    }
  }
  // The points outside the sweep that runs are shared from (an earlier sweep of the same file
  // with --only), as far as the shares go.
  std::set<std::string> wanted(ids.begin(), ids.end());
  for (int round = 0; round < 16; ++round) {
    bool copied = false;
    for (const auto& id : sharedSources(output, wanted)) {
      wanted.insert(id);
      if (scanPoint(output, id).own == "complete") continue;
      for (const auto& dir : dirs) {
        if (fs::equivalent(dir, output, ec) || scanPoint(dir, id).own != "complete") continue;
        copyPoint(dir, output, id);
        copied = true;
        break;
      }
    }
    if (!copied) break;
  }
  if (!fs::exists(output / "sweep.json")) writeJsonAtomically(output / "sweep.json", first);
  return mergeSweep(output, pivots);
}

SweepCounts mergeSweep(const fs::path& dir, const std::vector<SweepPivot>& pivots) {
  ScannedSweep scan = scanSweep(dir);
  const std::vector<std::string> parameters =
      scan.header["parameters"].get<std::vector<std::string>>();
  const Tables t = readTables(dir, scan.points, scan.states, scan.stateOf());
  if (!pivots.empty()) {
    // Checked against the finished sweep as the file's are against the experiment, then kept in
    // the manifest.
    std::vector<std::string> controllers;
    for (const auto& row : t.rows) {
      if (std::find(controllers.begin(), controllers.end(), row.controller) == controllers.end())
        controllers.push_back(row.controller);
    }
    Json& list = scan.header["pivots"];
    if (!list.is_array()) list = Json::array();
    for (const auto& p : pivots) {
      const std::string at = "--pivot " + p.metric + ":" + p.rows + ":" + p.columns +
                             (p.controller.empty() ? "" : "@" + p.controller) + ": ";
      checkPivot(p, parameters, controllers, t.metrics, at);
      const Json entry = {{"metric", p.metric},
                          {"rows", p.rows},
                          {"columns", p.columns},
                          {"controller", p.controller}};
      if (std::find(list.begin(), list.end(), entry) == list.end()) list.push_back(entry);
    }
  }
  writeJsonAtomically(dir / "sweep.json", manifest(scan.header, scan.points, scan.states));
  scan.counts.merged = true;
  scan.counts.failed_runs = t.failed_runs;
  writePointTable(dir, "table", scan.points, parameters, t);
  std::error_code ec;
  if (t.baselines.empty()) {
    for (const char* f : {"table_relative.csv", "table_relative.md", "table_relative.tex"})
      fs::remove(dir / f, ec);
  } else {
    writePointTable(dir, "table_relative", scan.points, parameters, relativeTables(t));
  }
  writeSummary(dir, scan.header, scan.points, parameters, t);
  writePivots(dir, scan.header, scan.points, t);
  return scan.counts;
}

SweepCounts verifySweep(const fs::path& dir) { return scanSweep(dir).counts; }

}  // namespace octane::experiments
