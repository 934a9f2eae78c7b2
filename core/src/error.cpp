#include "octane/core/error.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace octane {

std::string formatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

void requireSize(std::string_view what, Eigen::Index got, Eigen::Index expected) {
  if (got != expected) {
    std::ostringstream os;
    os << what << ": expected size " << expected << ", got " << got;
    throw Error(os.str());
  }
}

void requireShape(std::string_view what, const MatrixCRef& m, Eigen::Index rows,
                  Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    std::ostringstream os;
    os << what << ": expected a " << rows << " x " << cols << " matrix, got " << m.rows() << " x "
       << m.cols();
    throw Error(os.str());
  }
}

void requireFinite(std::string_view what, const MatrixCRef& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        std::ostringstream os;
        os << what << ": entry ";
        if (m.cols() == 1) {
          os << i;
        } else {
          os << "(" << i << ", " << j << ")";
        }
        os << " is " << m(i, j) << " (expected a finite number)";
        throw Error(os.str());
      }
    }
  }
}

void requirePositive(std::string_view what, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream os;
    os << what << ": expected a positive finite number, got " << value;
    throw Error(os.str());
  }
}

}  // namespace octane
