#include "octane/core/unavailable.hpp"

#include <string>

#include "octane/core/error.hpp"

namespace octane {

void throwUnavailable(std::string_view who, const OptionalLibrary& library) {
  std::string m(who);
  m += ": ";
  m += library.name;
  m += " is not available in this build of octane (install ";
  m += library.debian_package;
  m += " and configure again, with -D";
  m += library.option;
  m += "=ON)";
  throw Error(m);
}

}  // namespace octane
