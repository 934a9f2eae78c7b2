#pragma once
/// @file
/// Comparison tables: rows are runs (controller or setting), columns are chosen metrics with
/// units, rendered as Markdown (for the terminal and READMEs), CSV (for scripts) and LaTeX
/// (booktabs, for the paper).

#include <string>
#include <vector>

#include "octane/experiments/harness/run_metrics.hpp"

namespace octane::experiments {

struct TableColumn {
  std::string key;     ///< metric key, e.g. "u_rms.force" (CSV header)
  std::string header;  ///< printed header, e.g. "RMS force"
  std::string unit;    ///< printed as "header [unit]" unless empty
};

class ComparisonTable {
 public:
  explicit ComparisonTable(std::vector<TableColumn> columns, std::string row_header = "run");

  /// Adds a row; values.size() must equal the number of columns. NaN prints as "n/a".
  void addRow(std::string name, std::vector<double> values);
  /// A line printed under the table (Markdown: "Note: ..."; LaTeX: a comment after the tabular;
  /// not in the CSV), e.g. that a run ended early and why, so that its row is not read as a
  /// whole run.
  void addNote(std::string text);
  const std::vector<std::string>& notes() const noexcept { return notes_; }

  const std::vector<TableColumn>& columns() const noexcept { return columns_; }
  std::size_t rows() const noexcept { return names_.size(); }
  const std::string& rowName(std::size_t i) const { return names_.at(i); }
  double value(std::size_t row, std::size_t column) const { return values_.at(row).at(column); }

  /// GitHub-flavoured Markdown; numbers with `significant_digits` significant digits, '|' escaped.
  std::string markdown(int significant_digits = 4) const;
  /// RFC 4180 CSV with a header of metric keys; numbers at full precision ("%.17g").
  std::string csv() const;
  /// A booktabs tabular (\toprule, \midrule, \bottomrule); LaTeX specials escaped.
  std::string latex(int significant_digits = 4) const;

 private:
  std::vector<TableColumn> columns_;
  std::string row_header_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> values_;
  std::vector<std::string> notes_;
};

/// A table of the given metric keys over several runs. The label and unit of a column come from
/// the first run that has the key; a run without it gets NaN ("n/a"). Throws octane::Error
/// naming a key that no run has, with the keys available.
ComparisonTable makeComparisonTable(const std::vector<RunMetrics>& runs,
                                    const std::vector<std::string>& keys);

/// The same table (and notes) with every value divided by the baseline row's (unit "x <baseline>"), so that
/// a reader sees at a glance where a run is above (> 1) or below (< 1) the baseline. A zero
/// baseline value gives NaN ("n/a") unless the value is zero too (ratio 1). Throws octane::Error
/// if no row is called `baseline` (the message lists the rows).
ComparisonTable relativeTable(const ComparisonTable& table, const std::string& baseline);

/// Escapes LaTeX specials (\ & % $ # _ { } ~ ^) in text.
std::string escapeLatex(const std::string& text);

/// A number in LaTeX math: "$1.235$", "$5.6\\times10^{-5}$", "$10^{6}$", "$\\infty$"; NaN is
/// "n/a" (text). Plain LaTeX, no package needed.
std::string latexNumber(double value, int significant_digits = 4);

/// A unit in LaTeX text: words kept upright and separated by thin spaces ("N m" -> "N\\,m"),
/// "us" as a microsecond ("$\\mu$s"), "deg" as a degree sign, "^n" as a superscript; other
/// characters escaped.
std::string latexUnit(const std::string& unit);

}  // namespace octane::experiments
