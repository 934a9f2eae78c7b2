// Linked against octane::sundials of a build without SUNDIALS
// (tests/solvers/build_without_adapter.sh): the adapter is there with its whole interface, says
// that SUNDIALS is unavailable, validates its settings, and its factory and integrator refuse to
// be made with a message saying why; RK4 (octane/core/rk4.hpp) is unaffected.
#include "octane/core/rk4.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"
#include "unavailable_check.hpp"

namespace {

// x' = -x.
class Decay final : public octane::OdeSystem {
 public:
  int nx() const override { return 1; }
  void rhs(double, const octane::VectorCRef& x, const octane::VectorCRef&,
           octane::VectorRef xdot) override {
    xdot = -x;
  }
};

}  // namespace

int main() {
  namespace sv = octane::solvers;
  octane::testing::UnavailableCheck c;
  c.check(!sv::sundialsAvailable(), "sundialsAvailable() is false");
  sv::CvodeSettings bad;
  bad.rtol = -1.0;
  c.rejects("settings are still validated", "CvodeSettings.rtol",
            [&] { (void)sv::cvodesIntegrator(bad); });
  Decay system;
  c.refuses("the factory refuses to be made", "SUNDIALS", [] { (void)sv::cvodesIntegrator(); });
  c.refuses("the integrator refuses to be made", "SUNDIALS",
            [&] { sv::CvodeIntegrator cvode(system); });
  c.check(octane::rk4Integrator()(system)->nx() == 1, "RK4 is still made");
  return c.result();
}
