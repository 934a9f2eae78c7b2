// octane::sundials in a build without SUNDIALS (Debian's libsundials-dev was not found, or
// -DOCTANE_WITH_SUNDIALS=OFF): the same interface, settings validated as usual, and an integrator
// and factory that refuse to be made with a message saying so. RK4 (octane/core/rk4.hpp) is
// unaffected.
#include "octane/core/unavailable.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::solvers {
namespace {

constexpr OptionalLibrary kSundials{"SUNDIALS", "libsundials-dev", "OCTANE_WITH_SUNDIALS"};
constexpr const char* kWho = "CVODES integrator (cvodes)";

}  // namespace

bool sundialsAvailable() noexcept { return false; }

struct CvodeIntegrator::Impl {
  CvodeSettings settings;
  IntegratorStats stats;
};

CvodeIntegrator::CvodeIntegrator(OdeSystem&, const CvodeSettings& settings) {
  settings.validate();
  throwUnavailable(kWho, kSundials);
}
CvodeIntegrator::~CvodeIntegrator() = default;
int CvodeIntegrator::nx() const noexcept { return 0; }
int CvodeIntegrator::np() const noexcept { return 0; }
const CvodeSettings& CvodeIntegrator::settings() const noexcept { return impl_->settings; }
bool CvodeIntegrator::supportsSensitivities() const noexcept { return false; }
void CvodeIntegrator::integrate(double, double, VectorRef, const VectorCRef&) {
  throwUnavailable(kWho, kSundials);
}
void CvodeIntegrator::integrateWithSensitivities(double, double, VectorRef, const VectorCRef&,
                                                 MatrixRef, MatrixRef) {
  throwUnavailable(kWho, kSundials);
}
const IntegratorStats& CvodeIntegrator::stats() const noexcept { return impl_->stats; }
const IntegratorStats& CvodeIntegrator::lastCallStats() const noexcept { return impl_->stats; }
void CvodeIntegrator::resetStats() noexcept {}

octane::IntegratorFactory cvodesIntegrator(CvodeSettings settings) {
  settings.validate();
  throwUnavailable(kWho, kSundials);
}

}  // namespace octane::solvers
