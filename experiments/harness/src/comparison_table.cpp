#include "octane/experiments/harness/comparison_table.hpp"

#include <limits>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/recorder.hpp"

namespace octane::experiments {

namespace {

std::string formatNumber(double v, const char* format, int digits) {
  if (std::isnan(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, digits, v);
  return buffer;
}

std::string headerText(const TableColumn& c) {
  std::string text = c.header;
  if (!c.unit.empty()) {
    text += " [";
    text += c.unit;
    text += ']';
  }
  return text;
}

std::string escapeMarkdown(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

}  // namespace

std::string latexNumber(double v, int significant_digits) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "$\\infty$" : "$-\\infty$";
  const std::string text = formatNumber(v, "%.*g", significant_digits);
  const auto e = text.find('e');
  if (e == std::string::npos) return "$" + text + "$";
  // "5.6e-05" -> 5.6\times10^{-5}; "1e+06" -> 10^{6}.
  const std::string mantissa = text.substr(0, e);
  const int exponent = std::stoi(text.substr(e + 1));
  std::string out = "$";
  if (mantissa == "1") {
  } else if (mantissa == "-1") {
    out += '-';
  } else {
    out += mantissa;
    out += "\\times";
  }
  out += "10^{";
  out += std::to_string(exponent);
  out += "}$";
  return out;
}

std::string latexUnit(const std::string& unit) {
  // Words of the unit, separated by spaces (e.g. "N m", "m/s^2", "us", "x LS"); each known
  // SI word is typeset upright, "us" as a microsecond, "^n" as a superscript.
  std::string out;
  std::size_t i = 0;
  while (i < unit.size()) {
    if (unit[i] == ' ') {
      out += "\\,";
      ++i;
      continue;
    }
    std::size_t j = unit.find(' ', i);
    if (j == std::string::npos) j = unit.size();
    std::string word = unit.substr(i, j - i);
    std::string power;
    const auto caret = word.find('^');
    if (caret != std::string::npos) {
      power = word.substr(caret + 1);
      word = word.substr(0, caret);
    }
    if (word == "us") {
      out += "$\\mu$s";
    } else if (word == "deg") {
      out += "$^\\circ$";
    } else {
      out += escapeLatex(word);
    }
    if (!power.empty()) out += "$^{" + escapeLatex(power) + "}$";
    i = j;
  }
  return out;
}

std::string escapeLatex(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += ch;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

ComparisonTable::ComparisonTable(std::vector<TableColumn> columns, std::string row_header)
    : columns_(std::move(columns)), row_header_(std::move(row_header)) {}

void ComparisonTable::addRow(std::string name, std::vector<double> values) {
  if (values.size() != columns_.size()) {
    throw Error("comparison table row '" + name + "': expected " + std::to_string(columns_.size()) +
                " values, got " + std::to_string(values.size()));
  }
  names_.push_back(std::move(name));
  values_.push_back(std::move(values));
}

void ComparisonTable::addNote(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');  // one line (a LaTeX comment)
  notes_.push_back(std::move(text));
}

std::string ComparisonTable::markdown(int significant_digits) const {
  // Built by appending: GCC 12 reports a false -Wrestrict on `"literal" + std::string&&`.
  std::string out = "| ";
  out += escapeMarkdown(row_header_);
  out += " |";
  for (const auto& c : columns_) {
    out += ' ';
    out += escapeMarkdown(headerText(c));
    out += " |";
  }
  out += "\n|---|";
  for (std::size_t j = 0; j < columns_.size(); ++j) out += "---:|";
  out += '\n';
  for (std::size_t i = 0; i < names_.size(); ++i) {
    out += "| ";
    out += escapeMarkdown(names_[i]);
    out += " |";
    for (double v : values_[i]) {
      out += ' ';
      out += formatNumber(v, "%.*g", significant_digits);
      out += " |";
    }
    out += '\n';
  }
  for (const auto& note : notes_) {
    out += "\nNote: ";
    out += note;
    out += '\n';
  }
  return out;
}

std::string ComparisonTable::csv() const {
  std::string out = csvField(row_header_);
  for (const auto& c : columns_) {
    out += ',';
    out += csvField(c.key);
  }
  out += '\n';
  for (std::size_t i = 0; i < names_.size(); ++i) {
    out += csvField(names_[i]);
    for (double v : values_[i]) {
      out += ',';
      out += formatNumber(v, "%.*g", 17);
    }
    out += '\n';
  }
  return out;
}

std::string ComparisonTable::latex(int significant_digits) const {
  std::string out = "\\begin{tabular}{l";
  out.append(columns_.size(), 'r');
  out += "}\n\\toprule\n";
  out += escapeLatex(row_header_);
  for (const auto& c : columns_) {
    out += " & ";
    out += escapeLatex(c.header);
    if (!c.unit.empty()) {
      out += " [";
      out += latexUnit(c.unit);
      out += ']';
    }
  }
  out += " \\\\\n\\midrule\n";
  for (std::size_t i = 0; i < names_.size(); ++i) {
    out += escapeLatex(names_[i]);
    for (double v : values_[i]) {
      out += " & ";
      out += latexNumber(v, significant_digits);
    }
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  for (const auto& note : notes_) {
    out += "% Note: ";
    out += note;
    out += '\n';
  }
  return out;
}

ComparisonTable makeComparisonTable(const std::vector<RunMetrics>& runs,
                                    const std::vector<std::string>& keys) {
  std::vector<std::vector<NamedValue>> named;
  named.reserve(runs.size());
  for (const auto& r : runs) named.push_back(r.named());

  std::vector<TableColumn> columns;
  for (const auto& key : keys) {
    const NamedValue* found = nullptr;
    for (const auto& values : named) {
      for (const auto& v : values) {
        if (v.key == key) {
          found = &v;
          break;
        }
      }
      if (found != nullptr) break;
    }
    if (found == nullptr) {
      std::string available;
      if (!named.empty()) {
        for (const auto& v : named.front()) {
          if (!available.empty()) available += ", ";
          available += v.key;
        }
      }
      throw Error("comparison table: unknown metric key '" + key + "' (available: " + available +
                  ")");
    }
    columns.push_back({key, found->label, found->unit});
  }

  ComparisonTable table(std::move(columns));
  for (std::size_t r = 0; r < runs.size(); ++r) {
    std::vector<double> row;
    for (const auto& key : keys) {
      double value = std::nan("");
      for (const auto& v : named[r]) {
        if (v.key == key) {
          value = v.value;
          break;
        }
      }
      row.push_back(value);
    }
    table.addRow(runs[r].name, std::move(row));
  }
  return table;
}

ComparisonTable relativeTable(const ComparisonTable& table, const std::string& baseline) {
  std::size_t base = table.rows();
  std::string rows;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    if (table.rowName(i) == baseline) base = i;
    rows += (rows.empty() ? "" : ", ") + table.rowName(i);
  }
  if (base == table.rows()) {
    throw Error("comparison table: no run called '" + baseline +
                "' to compare against (runs: " + rows + ")");
  }
  std::vector<TableColumn> columns = table.columns();
  for (auto& c : columns) c.unit = "x " + baseline;
  ComparisonTable out(columns);
  for (std::size_t i = 0; i < table.rows(); ++i) {
    std::vector<double> values;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const double v = table.value(i, j), b = table.value(base, j);
      values.push_back(b != 0.0 ? v / b
                                : (v == 0.0 ? 1.0 : std::numeric_limits<double>::quiet_NaN()));
    }
    out.addRow(table.rowName(i), std::move(values));
  }
  for (const auto& note : table.notes()) out.addNote(note);
  return out;
}

}  // namespace octane::experiments
