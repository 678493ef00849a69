// `capillary_maugis` — capillary bridges in the pendular state, Maugis force
// with hysteresis (docs/MODEL.md §3, paper eq. 2):
//   * a meniscus of volume V_m forms only when the grains touch (h >= 0);
//   * it persists while the gap D = −h stays below D_r = V_m^(1/3) and breaks
//     when D reaches D_r; the pair is then cohesionless until it touches again;
//   * force (attractive, added to fn as a negative normal force):
//       F_cap = −F0                                    D <= 0
//       F_cap = −F0 [1 − 1/sqrt(1 + 4 V_m/(π a D²))]    0 < D < D_r
//     with F0 = π a γ cosθ and a = 4 R* (a = diameter for equal spheres).
// History: one column `bridge` (1 = meniscus present, 0 = none).  It is
// carried across neighbour rebuilds by the store; a pair leaving the reach
// R_i + R_j + D_r is zeroed by the kernel, which is the rupture itself.
// A bridged pair that does not touch (h <= 0) is flagged kDistant (zd).
// Roles: cohesion.  range() = D_r, so the neighbour search covers menisci.
// Scales: the law does not know the reference diameter, so it reports
// γ cosθ (N/m) and D_r = V_m^(1/3) (m); the protocols form F0 = π a γ cosθ.
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/laws/maugis_bridge.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("V_m", "m^3", NAN, 0.0, kUnbounded, "meniscus volume (reference case: 1e-3 a^3)", true),
    real_param("gamma", "N/m", 0.0727, 0.0, kUnbounded, "surface tension of the liquid (water at 20 C: 0.0727)", true),
    real_param("theta", "rad", 0.0, 0.0, M_PI / 2, "wetting angle (0: perfectly wetting)"),
};

class CapillaryMaugis final : public ContactLaw {
 public:
  explicit CapillaryMaugis(const ParamValues& p)
      : V_m_(p.real("V_m")), gcos_(p.real("gamma") * std::cos(p.real("theta"))), D_r_(std::cbrt(V_m_)) {}

  unsigned roles() const override { return kRoleCohesion; }
  double range() const override { return D_r_; }
  std::vector<HistoryColumn> history() const override { return {{"bridge", "1", false}}; }  // symmetric
  unsigned scales() const override { return kScaleGammaCosTheta | kScaleRuptureDistance; }
  double scale(LawScale which) const override {
    return which == kScaleGammaCosTheta ? gcos_ : which == kScaleRuptureDistance ? D_r_ : NAN;
  }

  // Branch-free simd loop (contact_batch.hpp).
  void compute(const ContactBatch& b) const override {
    const std::size_t n = b.n;
    const double D_r = D_r_, V_m = V_m_, gcos = gcos_;
    const double* __restrict hh = b.h;
    const double* __restrict Rstar = b.Rstar;
    double* __restrict bridge = b.hist[0];
    double* __restrict fn = b.fn;
    std::uint64_t* __restrict flags = b.flags;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const double h = hh[k];
      const double br = bridge[k];
      const bool touch = h >= 0.0;          // touching: a meniscus forms (or is kept)
      const bool rupture = -h >= D_r;       // (when apart)
      // apart and never touched since the last rupture: no meniscus
      const bool acts = touch | ((br != 0.0) & !rupture);
      bridge[k] = touch ? 1.0 : rupture ? 0.0 : br;
      const double a = 4.0 * Rstar[k];
      const double F0 = M_PI * a * gcos;
      const double c = 4.0 * V_m / (M_PI * a);
      const double f = laws::maugis_attraction(F0, c, -h);
      fn[k] = acts ? fn[k] - f : fn[k];
      flags[k] |= (acts & !(h > 0.0)) ? kDistant : 0;
    }
    if (b.energy != nullptr) {  // energy budget: U = ∫_0^D |F_cap| dD' while a meniscus acts
      double* __restrict uc = b.energy[kEnergyCapillary];
#pragma omp simd
      for (std::size_t k = 0; k < n; ++k) {
        const double a = 4.0 * Rstar[k];
        const double F0 = M_PI * a * gcos;
        const double c = 4.0 * V_m / (M_PI * a);
        const double D = -hh[k];
        // F0 (D + sqrt(c) − sqrt(D² + c)) = F0 D (1 − D/(q + sqrt(c))) for D > 0, F0 D in contact
        const double sc = std::sqrt(c), q = std::sqrt(D * D + c);
        const double u = D > 0.0 ? F0 * D * (1.0 - D / (q + sc)) : F0 * D;
        uc[k] += bridge[k] != 0.0 ? u : 0.0;  // the bridge column as just updated: a meniscus acts
      }
    }
  }

 private:
  double V_m_, gcos_, D_r_;
};

}  // namespace

WETDEM_CONTACT_LAW(
    "capillary_maugis", "1.0",
    "capillary bridge (Maugis), formed at contact, broken at D_r = V_m^(1/3); F0 = pi a gamma cos(theta)", kParams,
    CapillaryMaugis)
