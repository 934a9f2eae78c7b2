#include "octane/experiments/harness/trajectory_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "octane/core/error.hpp"

namespace octane::experiments {

Vector recordedStateAt(const std::filesystem::path& file, double t, int nx) {
  if (nx < 1) throw Error("recordedStateAt: expected nx >= 1, got " + std::to_string(nx));
  std::ifstream in(file);
  if (!in) throw Error("'" + file.string() + "': cannot open the trajectory file");
  std::string line;
  bool header = true;
  int number = 0;
  double best_gap = -1.0;
  Vector best(nx), row(nx + 1);
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    if (header) {  // the column names
      header = false;
      continue;
    }
    std::stringstream cells(line);
    std::string cell;
    for (int i = 0; i <= nx; ++i) {
      if (!std::getline(cells, cell, ',')) {
        throw Error("'" + file.string() + "' line " + std::to_string(number) + ": expected t and " +
                    std::to_string(nx) + " states, got " + std::to_string(i) + " columns");
      }
      std::size_t used = 0;
      try {
        row(i) = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0) {
        throw Error("'" + file.string() + "' line " + std::to_string(number) +
                    ": expected numbers in the time and state columns, got '" + cell + "'");
      }
    }
    const double gap = std::abs(row(0) - t);
    if (best_gap < 0.0 || gap < best_gap) {
      best_gap = gap;
      best = row.tail(nx);
    }
  }
  if (best_gap < 0.0 || best_gap > 1e-6) {
    std::ostringstream os;
    os << "'" << file.string() << "' has no row at t = " << t;
    throw Error(os.str());
  }
  return best;
}

}  // namespace octane::experiments
