// `linear` — linear contact elasticity with Coulomb friction (docs/MODEL.md §3,
// "Linear normal" and the linear variant of the tangential law):
//   F_N^E = K_N h                          (h > 0)
//   dF_T = −K_T du_T,  |F_T| <= μ F_N^E    (wetdem/laws/tangential_spring.hpp)
// Stored energy (energy budget): ½ K_N h² and |F_T|²/(2 K_T).
// Roles: normal + tangential.  History: the tangential force (3 columns).
// Add `viscous` for damping, `capillary_maugis` for menisci and
// `rolling_pivoting` for rolling resistance (the paper's RR case).
// Time step: a closing pair within reach gets k_step = K_N (contact_batch.hpp).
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
  unsigned scales() const override { return kScaleNormalStiffness; }
  double scale(LawScale which) const override { return which == kScaleNormalStiffness ? kn_ : NAN; }

  // One branch-free simd loop (contact_batch.hpp).
  void compute(const ContactBatch& b) const override {
    const std::size_t n = b.n;
    const double dt = b.dt, kN = kn_, kT = kt_, mu = mu_;
    const double* __restrict hh = b.h;
    const double* __restrict nx = b.nx;
    const double* __restrict ny = b.ny;
    const double* __restrict nz = b.nz;
    const double* __restrict wmx = b.wmx;
    const double* __restrict wmy = b.wmy;
    const double* __restrict wmz = b.wmz;
    const double* __restrict vcx = b.vcx;
    const double* __restrict vcy = b.vcy;
    const double* __restrict vcz = b.vcz;
    double* __restrict hx = b.hist[0];
    double* __restrict hy = b.hist[1];
    double* __restrict hz = b.hist[2];
    double* __restrict fe_out = b.fn_elastic;
    double* __restrict kn = b.kn;
    double* __restrict fn = b.fn;
    double* __restrict ftx = b.ftx;
    double* __restrict fty = b.fty;
    double* __restrict ftz = b.ftz;
    std::uint64_t* __restrict flags = b.flags;
    const double* __restrict hdot = b.hdot;
    double* __restrict ks = b.k_step;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const double h = hh[k];
      // a closing pair within reach will touch at K_N: the time step must resolve it already
      ks[k] = hdot[k] > 0.0 ? kN : 0.0;
      const bool touch = !(h <= 0.0);  // open: no elastic force, the tangential spring is released
      const double fe = kN * h;
      fe_out[k] = touch ? fe : fe_out[k];
      kn[k] = touch ? kN : kn[k];
      fn[k] = touch ? fn[k] + fe : fn[k];
      laws::TangentialState f{hx[k], hy[k], hz[k]};
      const double wn = wmx[k] * nx[k] + wmy[k] * ny[k] + wmz[k] * nz[k];
      laws::turn_with_pair(f, nx[k], ny[k], nz[k], wn, dt);
      const bool slide = laws::increment_and_slide(f, nx[k], ny[k], nz[k], vcx[k], vcy[k], vcz[k], kT, dt, mu, fe);
      hx[k] = touch ? f.fx : 0.0;
      hy[k] = touch ? f.fy : 0.0;
      hz[k] = touch ? f.fz : 0.0;
      ftx[k] = touch ? ftx[k] + f.fx : ftx[k];
      fty[k] = touch ? fty[k] + f.fy : fty[k];
      ftz[k] = touch ? ftz[k] + f.fz : ftz[k];
      flags[k] |= (touch & slide) ? kSliding : 0;
    }
    if (b.energy != nullptr) {  // energy budget: ½ K_N h², |F_T|²/(2 K_T)
      double* __restrict un = b.energy[kEnergyNormal];
      double* __restrict ut = b.energy[kEnergyTangential];
      const double half_inv_kt = kT > 0.0 ? 0.5 / kT : 0.0;
#pragma omp simd
      for (std::size_t k = 0; k < n; ++k) {
        const double h = hh[k];
        const bool touch = h > 0.0;
        un[k] += touch ? 0.5 * kN * h * h : 0.0;
        ut[k] += (hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k]) * half_inv_kt;
      }
    }
  }

 private:
  double kn_, kt_, mu_;
};

}  // namespace

WETDEM_CONTACT_LAW("linear", "1.0", "linear normal spring K_N, tangential spring K_T with Coulomb friction", kParams,
                   Linear)
