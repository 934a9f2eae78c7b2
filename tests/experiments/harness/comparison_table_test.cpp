#include "octane/experiments/harness/comparison_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

ComparisonTable tinyTable() {
  ComparisonTable t({{"u_rms.force", "RMS force", "N"}, {"failures", "failed_steps", ""}});
  t.addRow("LQR a&b", {1.234567, 0.0});
  t.addRow("LQR|c", {-0.5, std::nan("")});
  return t;
}

TEST(ComparisonTable, RelativeToABaselineRow) {
  ComparisonTable t({{"a", "A", "N"}, {"b", "B", ""}, {"c", "C", ""}});
  t.addRow("LS", {2.0, 0.0, 0.0});
  t.addRow("OCA", {1.0, 0.0, 3.0});
  const ComparisonTable r = relativeTable(t, "LS");
  EXPECT_EQ(r.columns()[0].unit, "x LS");
  EXPECT_DOUBLE_EQ(r.value(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(r.value(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(r.value(1, 1), 1.0);    // 0 / 0: equal
  EXPECT_TRUE(std::isnan(r.value(1, 2)));  // 3 / 0: undefined
  try {
    relativeTable(t, "NMPC");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("LS, OCA"), std::string::npos) << e.what();
  }
}

TEST(ComparisonTable, Markdown) {
  EXPECT_EQ(tinyTable().markdown(),
            "| run | RMS force [N] | failed_steps |\n"
            "|---|---:|---:|\n"
            "| LQR a&b | 1.235 | 0 |\n"
            "| LQR\\|c | -0.5 | n/a |\n");
}

TEST(ComparisonTable, Csv) {
  ComparisonTable t({{"u_rms.force", "RMS force", "N"}, {"x,y", "xy", ""}});
  t.addRow("LQR \"fast\"", {0.1, 2.0});
  EXPECT_EQ(t.csv(),
            "run,u_rms.force,\"x,y\"\n"
            "\"LQR \"\"fast\"\"\",0.10000000000000001,2\n");
}

TEST(ComparisonTable, Latex) {
  EXPECT_EQ(tinyTable().latex(),
            "\\begin{tabular}{lrr}\n"
            "\\toprule\n"
            "run & RMS force [N] & failed\\_steps \\\\\n"
            "\\midrule\n"
            "LQR a\\&b & $1.235$ & $0$ \\\\\n"
            "LQR|c & $-0.5$ & n/a \\\\\n"
            "\\bottomrule\n"
            "\\end{tabular}\n");
}

TEST(ComparisonTable, LatexTypesetsNumbersAsNumbers) {
  EXPECT_EQ(latexNumber(5.6e-5, 2), "$5.6\\times10^{-5}$");
  EXPECT_EQ(latexNumber(-2.5e12, 3), "$-2.5\\times10^{12}$");
  EXPECT_EQ(latexNumber(1e6, 4), "$10^{6}$");
  EXPECT_EQ(latexNumber(-1e-7, 4), "$-10^{-7}$");
  EXPECT_EQ(latexNumber(1234.5, 4), "$1234$");
  EXPECT_EQ(latexNumber(0.0, 4), "$0$");
  EXPECT_EQ(latexNumber(std::nan(""), 4), "n/a");
  EXPECT_EQ(latexNumber(std::numeric_limits<double>::infinity(), 4), "$\\infty$");
}

TEST(ComparisonTable, LatexTypesetsUnitsAsUnits) {
  EXPECT_EQ(latexUnit("us"), "$\\mu$s");
  EXPECT_EQ(latexUnit("N m"), "N\\,m");
  EXPECT_EQ(latexUnit("m/s^2"), "m/s$^{2}$");
  EXPECT_EQ(latexUnit("deg"), "$^\\circ$");
  EXPECT_EQ(latexUnit("x LS_1"), "x\\,LS\\_1");
  ComparisonTable t({{"compute_median", "compute median", "us"}});
  t.addRow("NMPC", {5.6e-5});
  EXPECT_NE(t.latex(2).find("compute median [$\\mu$s]"), std::string::npos) << t.latex(2);
  EXPECT_NE(t.latex(2).find("$5.6\\times10^{-5}$"), std::string::npos) << t.latex(2);
}

TEST(ComparisonTable, EscapesEveryLatexSpecial) {
  EXPECT_EQ(
      escapeLatex("a\\b&c%d$e#f_g{h}i~j^k"),
      "a\\textbackslash{}b\\&c\\%d\\$e\\#f\\_g\\{h\\}i\\textasciitilde{}j\\textasciicircum{}k");
}

TEST(ComparisonTable, FromRunMetricsSelectsColumnsByKey) {
  RunMetrics a;
  a.name = "A";
  a.inputs = {{"force", "N", 1.0, 2.0}};
  a.final_error = Vector::Zero(0);
  RunMetrics b = a;
  b.name = "B";
  b.inputs[0].rms = 3.0;
  b.extra.push_back({"wrench", "peak wrench", "N m", 9.0});
  const ComparisonTable t = makeComparisonTable({a, b}, {"u_rms.force", "wrench"});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.columns()[0].header, "RMS force");
  EXPECT_EQ(t.columns()[0].unit, "N");
  EXPECT_EQ(t.columns()[1].unit, "N m");
  EXPECT_DOUBLE_EQ(t.value(1, 0), 3.0);
  EXPECT_TRUE(std::isnan(t.value(0, 1)));  // A has no wrench metric
  EXPECT_DOUBLE_EQ(t.value(1, 1), 9.0);
  try {
    makeComparisonTable({a}, {"u_rms.forse"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown metric key 'u_rms.forse'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("u_rms.force"), std::string::npos);
  }
  EXPECT_THROW(ComparisonTable({{"a", "a", ""}}).addRow("r", {1.0, 2.0}), Error);
}

}  // namespace
}  // namespace octane::experiments
