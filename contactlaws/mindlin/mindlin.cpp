// `mindlin` — incremental Mindlin-type tangential elasticity with Coulomb
// friction for Hertz contacts (MODEL.md §3):
//   K_T = (2 − 2ν)/(2 − ν) K_N            (K_N: tangent stiffness of the normal law)
//   dF_T = −K_T du_T,  |F_T| <= μ F_N^E   (wetdem/laws/tangential_spring.hpp)
// When K_T decreases (the contact unloads), the stored elastic F_T is first
// scaled by K_T,new/K_T,old, so that the elastic energy F_T²/(2 K_T) never
// grows without work: a closed load–unload cycle creates no energy.  F_T is
// kept in the tangent plane and turned with the pair (objectivity).  Coulomb
// uses the elastic normal force only (not the capillary attraction, not the
// viscous force).
// Roles: tangential.  Needs fn_elastic and kn (put hertz before it).
// History: the elastic tangential force (3 columns) and the previous K_T.
// All four are released when the contact opens (h <= 0).
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/laws/tangential_spring.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("nu", "1", 0.3, -1.0, 0.5, "Poisson's ratio: K_T/K_N = (2 - 2 nu)/(2 - nu) (use hertz's value)", true),
    real_param("mu", "1", 0.3, 0.0, kUnbounded, "Coulomb friction coefficient on the elastic normal force"),
};

class Mindlin final : public ContactLaw {
 public:
  explicit Mindlin(const ParamValues& p)
      : ratio_((2.0 - 2.0 * p.real("nu")) / (2.0 - p.real("nu"))), mu_(p.real("mu")) {}

  unsigned roles() const override { return kRoleTangential; }
  unsigned needs() const override { return kQuantityFnElastic | kQuantityKn; }
  std::vector<HistoryColumn> history() const override {
    // the force on j changes sign when i and j are exchanged; K_T does not
    return {{"ft_x", "N", true}, {"ft_y", "N", true}, {"ft_z", "N", true}, {"kt", "N/m", false}};
  }

  void compute(const ContactBatch& b) const override {
    double* hx = b.hist[0];
    double* hy = b.hist[1];
    double* hz = b.hist[2];
    double* hk = b.hist[3];
    for (std::size_t k = 0; k < b.n; ++k) {
      const std::uint32_t p = b.pair[k];
      if (!(b.h[k] > 0.0)) {  // open: the tangential spring is released
        hx[p] = hy[p] = hz[p] = hk[p] = 0.0;
        continue;
      }
      const double kt = ratio_ * b.kn[k];
      laws::TangentialState f{hx[p], hy[p], hz[p]};
      const double kt_old = hk[p];
      if (kt < kt_old) {  // unloading: F_T ← F_T K_T,new/K_T,old
        const double s = kt / kt_old;
        f.fx *= s;
        f.fy *= s;
        f.fz *= s;
      }
      const double wn = b.wmx[k] * b.nx[k] + b.wmy[k] * b.ny[k] + b.wmz[k] * b.nz[k];
      laws::turn_with_pair(f, b.nx[k], b.ny[k], b.nz[k], wn, b.dt);
      if (laws::increment_and_slide(f, b.nx[k], b.ny[k], b.nz[k], b.vcx[k], b.vcy[k], b.vcz[k], kt, b.dt, mu_,
                                    b.fn_elastic[k]))
        b.flags[k] |= kSliding;
      hx[p] = f.fx;
      hy[p] = f.fy;
      hz[p] = f.fz;
      hk[p] = kt;
      b.ftx[k] += f.fx;
      b.fty[k] += f.fy;
      b.ftz[k] += f.fz;
    }
  }

 private:
  double ratio_, mu_;
};

}  // namespace

WETDEM_CONTACT_LAW("mindlin", "1.0",
                   "incremental tangential spring K_T = (2-2nu)/(2-nu) K_N, rescaled on unloading, Coulomb mu F_N^E",
                   kParams, Mindlin)
