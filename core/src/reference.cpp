#include "octane/core/reference.hpp"

#include <utility>

#include "octane/core/error.hpp"

namespace octane {

ConstantReference::ConstantReference(Vector x_ref, Vector u_ref)
    : x_ref_(std::move(x_ref)), u_ref_(std::move(u_ref)) {
  requireFinite("constant reference state", x_ref_);
  requireFinite("constant reference input", u_ref_);
}

void ConstantReference::evaluate(double, VectorRef x_ref, VectorRef u_ref) const {
  x_ref = x_ref_;
  u_ref = u_ref_;
}

}  // namespace octane
