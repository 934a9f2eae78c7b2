// Test plug-ins (tests/experiments/harness/plugins/CMakeLists.txt builds this file several
// ways): a damped oscillator model "test_oscillator" (key stiffness) and a controller type
// "test_hold" that holds the reference input. TEST_PLUGIN_BUILTIN_CLASH also registers
// "cart_pole" (a built-in type); TEST_PLUGIN_VARIANT changes the file's bytes only.

#include <memory>
#include <string>

#include "octane/core/autodiff.hpp"
#include "octane/core/controller.hpp"
#include "octane/experiments/harness/plugin.hpp"

namespace {

namespace ex = octane::experiments;

struct Oscillator {
  double stiffness;
  template <class X, class U, class P, class Xdot>
  void operator()(const X& x, const U& u, const P& /*p*/, Xdot& xdot) const {
    xdot[0] = x[1];
    xdot[1] = -stiffness * x[0] - 0.5 * x[1] + u[0];
  }
};

ex::ModelInstance makeOscillator(ex::ConfigNode& table) {
  ex::ModelInstance m;
  m.model = octane::makeAutoDiffDynamics<2, 1>("test_oscillator",
                                               Oscillator{table.positiveNumber("stiffness", 1.0)},
                                               {"q", "qdot"}, {"force"});
  return m;
}

class Hold final : public octane::Controller {
 public:
  explicit Hold(std::string name) : Controller(std::move(name), 2, 1), x_ref_(2), u_ref_(1) {}

 private:
  void doReset(double /*t0*/, const octane::VectorCRef& /*x0*/) override {}
  void doComputeInput(double t, const octane::VectorCRef& /*x*/,
                      const octane::ReferenceTrajectory& reference, octane::VectorRef u,
                      octane::ControllerStats& /*stats*/) override {
    reference.evaluate(t, x_ref_, u_ref_);
    u = u_ref_;
  }
  octane::Vector x_ref_, u_ref_;
};

}  // namespace

#ifdef TEST_PLUGIN_VARIANT
extern "C" const char test_plugin_variant[] = "another build of the same plug-in";
#endif

OCTANE_PLUGIN(registry) {
  registry.addModel("test_oscillator", makeOscillator, "stiffness = 1.0\n");
  registry.addController(
      "test_hold",
      [](ex::ConfigNode& /*table*/, const ex::ControllerContext& context) {
        return std::make_unique<Hold>(context.name);
      },
      "holds the reference input\n");
#ifdef TEST_PLUGIN_BUILTIN_CLASH
  registry.addModel("cart_pole", makeOscillator);
#endif
}
