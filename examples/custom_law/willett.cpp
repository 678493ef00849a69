// `willett` — an example of a contact law written outside the wetdem tree:
// the capillary bridge of Willett et al. (Langmuir 16, 2000, closed form for
// two spheres) with the rupture distance of Lian et al. (1993), and the same
// hysteresis as `capillary_maugis`:
//   * a liquid bridge of volume V forms only when the grains touch (h >= 0)
//     and breaks when the gap S = −h reaches S_c = (1 + θ/2) V^(1/3);
//   * F = −2π R γ cosθ / (1 + 2.1 Ŝ + 10 Ŝ²),   Ŝ = (S/2) sqrt(R/V)   (S > 0),
//     F = −2π R γ cosθ in contact, with R = 2 R* (the radius for equal spheres).
// At contact the force is π a γ cosθ (a = 2R), the F0 of the paper.
//
// Everything a law needs comes from the installed headers: the interface
// (wetdem/contact_law.hpp), the batch (wetdem/contact_batch.hpp) and the entry
// point macro (wetdem/module.hpp).  Build with find_package(wetdem) and
// wetdem_add_module(law willett SOURCES willett.cpp), see CMakeLists.txt.
#include <cmath>
#include <wetdem/contact_law.hpp>
#include <wetdem/module.hpp>

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("V", "m^3", NAN, 0.0, kUnbounded, "liquid bridge volume", true),
    real_param("gamma", "N/m", 0.0727, 0.0, kUnbounded, "surface tension (water at 20 C: 0.0727)", true),
    real_param("theta", "rad", 0.0, 0.0, M_PI / 2, "contact angle (0: perfectly wetting)"),
};

class Willett final : public ContactLaw {
 public:
  explicit Willett(const ParamValues& p)
      : V_(p.real("V")),
        theta_(p.real("theta")),
        gcos_(p.real("gamma") * std::cos(theta_)),
        Sc_((1.0 + 0.5 * theta_) * std::cbrt(V_)) {}

  unsigned roles() const override { return kRoleCohesion; }
  double range() const override { return Sc_; }
  // a flag: unchanged when the kernel exchanges i and j (odd = false)
  std::vector<HistoryColumn> history() const override { return {{"bridge", "1", false}}; }
  std::optional<double> scale(std::string_view name) const override {
    if (name == "D_r") return Sc_;
    if (name == "gamma_cos_theta") return gcos_;
    if (name == "F0_per_diameter") return M_PI * gcos_;
    return std::nullopt;
  }

  void compute(const ContactBatch& b) const override {
    double* bridge = b.hist[0];
    for (std::size_t k = 0; k < b.n; ++k) {
      const std::uint32_t p = b.pair[k];
      const double h = b.h[k];
      if (h >= 0.0) {
        bridge[p] = 1.0;  // touching: the bridge forms
      } else if (bridge[p] == 0.0) {
        continue;  // no bridge since the last rupture
      } else if (-h >= Sc_) {
        bridge[p] = 0.0;  // rupture
        continue;
      }
      const double R = 2.0 * b.Rstar[k];
      const double F0 = 2.0 * M_PI * R * gcos_;
      double f = F0;
      if (h < 0.0) {
        const double s = 0.5 * (-h) * std::sqrt(R / V_);
        f = F0 / (1.0 + 2.1 * s + 10.0 * s * s);
      }
      b.fn[k] -= f;
      if (!(h > 0.0)) b.flags[k] |= kDistant;
    }
  }

 private:
  double V_, theta_, gcos_, Sc_;
};

}  // namespace

WETDEM_CONTACT_LAW("willett", "1.0",
                   "capillary bridge (Willett et al. 2000), formed at contact, broken at (1 + theta/2) V^(1/3)",
                   kParams, Willett)
