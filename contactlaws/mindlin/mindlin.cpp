// `mindlin` — incremental Mindlin-type tangential elasticity with Coulomb
// friction for Hertz contacts (docs/MODEL.md §3):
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

  // One branch-free simd loop (contact_batch.hpp): every pair is computed and
  // the open ones (h <= 0) are then released by selects.
  void compute(const ContactBatch& b) const override {
    const std::size_t n = b.n;
    const double dt = b.dt, ratio = ratio_, mu = mu_;
    const double* __restrict h = b.h;
    const double* __restrict nx = b.nx;
    const double* __restrict ny = b.ny;
    const double* __restrict nz = b.nz;
    const double* __restrict kn = b.kn;
    const double* __restrict fe = b.fn_elastic;
    const double* __restrict wmx = b.wmx;
    const double* __restrict wmy = b.wmy;
    const double* __restrict wmz = b.wmz;
    const double* __restrict vcx = b.vcx;
    const double* __restrict vcy = b.vcy;
    const double* __restrict vcz = b.vcz;
    double* __restrict hx = b.hist[0];
    double* __restrict hy = b.hist[1];
    double* __restrict hz = b.hist[2];
    double* __restrict hk = b.hist[3];
    double* __restrict ftx = b.ftx;
    double* __restrict fty = b.fty;
    double* __restrict ftz = b.ftz;
    std::uint64_t* __restrict flags = b.flags;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const bool touch = h[k] > 0.0;  // open: the tangential spring is released
      const double kt = ratio * kn[k];
      laws::TangentialState f{hx[k], hy[k], hz[k]};
      const double kt_old = hk[k];
      const bool unload = kt < kt_old;  // unloading: F_T ← F_T K_T,new/K_T,old
      const double s = kt / kt_old;
      f.fx = unload ? f.fx * s : f.fx;
      f.fy = unload ? f.fy * s : f.fy;
      f.fz = unload ? f.fz * s : f.fz;
      const double wn = wmx[k] * nx[k] + wmy[k] * ny[k] + wmz[k] * nz[k];
      laws::turn_with_pair(f, nx[k], ny[k], nz[k], wn, dt);
      const bool slide = laws::increment_and_slide(f, nx[k], ny[k], nz[k], vcx[k], vcy[k], vcz[k], kt, dt, mu, fe[k]);
      hx[k] = touch ? f.fx : 0.0;
      hy[k] = touch ? f.fy : 0.0;
      hz[k] = touch ? f.fz : 0.0;
      hk[k] = touch ? kt : 0.0;
      ftx[k] = touch ? ftx[k] + f.fx : ftx[k];
      fty[k] = touch ? fty[k] + f.fy : fty[k];
      ftz[k] = touch ? ftz[k] + f.fz : ftz[k];
      flags[k] |= (touch & slide) ? kSliding : 0;
    }
    if (b.energy != nullptr) {  // energy budget: |F_T|²/(2 K_T) with the current K_T
      double* __restrict ut = b.energy[kEnergyTangential];
#pragma omp simd
      for (std::size_t k = 0; k < n; ++k) {
        const double f2 = hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k];
        ut[k] += hk[k] > 0.0 ? 0.5 * f2 / hk[k] : 0.0;
      }
    }
  }

 private:
  double ratio_, mu_;
};

}  // namespace

WETDEM_CONTACT_LAW("mindlin", "1.0",
                   "incremental tangential spring K_T = (2-2nu)/(2-nu) K_N, rescaled on unloading, Coulomb mu F_N^E",
                   kParams, Mindlin)
