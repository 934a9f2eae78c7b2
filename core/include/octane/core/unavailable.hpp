#pragma once
/// @file
/// The one message of an optional adapter built as a stub (docs/architecture.md, "An adapter may
/// be optional"): solvers/nlopt, solvers/sparse and solvers/sundials keep their interface in a
/// build without their library, and whatever would need the library throws octane::Error saying
/// that it is not available in this build, which Debian package to install and which option
/// turns the adapter on.

#include <string_view>

namespace octane {

/// An optional third-party library: its name, the Debian package that provides it, and the CMake
/// option that builds its adapter ("NLopt", "libnlopt-cxx-dev", "OCTANE_WITH_NLOPT").
struct OptionalLibrary {
  std::string_view name;
  std::string_view debian_package;
  std::string_view option;
};

/// Throws octane::Error("<who>: <name> is not available in this build of octane (install
/// <debian_package> and configure again, with -D<option>=ON)").
[[noreturn]] void throwUnavailable(std::string_view who, const OptionalLibrary& library);

}  // namespace octane
