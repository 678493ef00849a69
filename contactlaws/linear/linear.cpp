// `linear` — linear contact elasticity with Coulomb friction (MODEL.md §3,
// "Linear normal" and the linear variant of the tangential law):
//   F_N^E = K_N h                          (h > 0)
//   dF_T = −K_T du_T,  |F_T| <= μ F_N^E    (wetdem/laws/tangential_spring.hpp)
// Roles: normal + tangential.  History: the tangential force (3 columns).
// Add `viscous` for damping, `capillary_maugis` for menisci and
// `rolling_pivoting` for rolling resistance (the paper's RR case).
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/laws/tangential_spring.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("K_N", "N/m", NAN, 0.0, kUnbounded, "normal stiffness", true),
    real_param("K_T_over_K_N", "1", 1.0, 0.0, kUnbounded, "tangential stiffness ratio K_T/K_N (paper RR case: 1)"),
    real_param("mu", "1", 0.3, 0.0, kUnbounded, "Coulomb friction coefficient on the elastic normal force"),
};

class Linear final : public ContactLaw {
 public:
  explicit Linear(const ParamValues& p)
      : kn_(p.real("K_N")), kt_(p.real("K_T_over_K_N") * p.real("K_N")), mu_(p.real("mu")) {}

  unsigned roles() const override { return kRoleNormal | kRoleTangential; }
  unsigned provides() const override { return kQuantityFnElastic | kQuantityKn; }
  std::vector<HistoryColumn> history() const override {
    return {{"ft_x", "N", true}, {"ft_y", "N", true}, {"ft_z", "N", true}};  // force on j: odd
  }
  std::optional<double> scale(std::string_view name) const override {
    if (name == "K_N") return kn_;
    return std::nullopt;
  }

  void compute(const ContactBatch& b) const override {
    double* hx = b.hist[0];
    double* hy = b.hist[1];
    double* hz = b.hist[2];
    for (std::size_t k = 0; k < b.n; ++k) {
      const std::uint32_t p = b.pair[k];
      const double h = b.h[k];
      if (h <= 0.0) {  // open: no elastic force, the tangential spring is released
        hx[p] = hy[p] = hz[p] = 0.0;
        continue;
      }
      const double fe = kn_ * h;
      b.fn_elastic[k] = fe;
      b.kn[k] = kn_;
      b.fn[k] += fe;
      laws::TangentialState f{hx[p], hy[p], hz[p]};
      const double wn = b.wmx[k] * b.nx[k] + b.wmy[k] * b.ny[k] + b.wmz[k] * b.nz[k];
      laws::turn_with_pair(f, b.nx[k], b.ny[k], b.nz[k], wn, b.dt);
      if (laws::increment_and_slide(f, b.nx[k], b.ny[k], b.nz[k], b.vcx[k], b.vcy[k], b.vcz[k], kt_, b.dt, mu_, fe))
        b.flags[k] |= kSliding;
      hx[p] = f.fx;
      hy[p] = f.fy;
      hz[p] = f.fz;
      b.ftx[k] += f.fx;
      b.fty[k] += f.fy;
      b.ftz[k] += f.fz;
    }
  }

 private:
  double kn_, kt_, mu_;
};

}  // namespace

WETDEM_CONTACT_LAW("linear", "1.0", "linear normal spring K_N, tangential spring K_T with Coulomb friction", kParams,
                   Linear)
