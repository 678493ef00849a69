// `viscous` — normal viscous damping in contacts (MODEL.md §3):
//   F_N^v = α_N dh/dt,   α_N = 2 ζ sqrt(m* K_N),
// with K_N the current tangent stiffness written by the normal law, acting
// only in contact (h > 0), repulsive counted positive, so it opposes the
// normal relative velocity.  For a linear spring this gives the restitution
// coefficient e = exp(−π ζ / sqrt(1 − ζ²)).  With `clamp`, the sum
// F_N^E + F_N^v is not allowed to become attractive.  The damping force does
// not enter the Coulomb condition (the tangential law reads fn_elastic only).
//
// NOT IN THE PAPER (default off): `zeta_roll` adds a viscous moment against
// the relative rotation of grains in contact, M_i = −α_R (ω_i − ω_j) with
// α_R = 2 ζ_roll sqrt(m* K_N) R*² (the normal dashpot acting at a lever R*),
// like the viscous resistance of a liquid bridge to rolling and pivoting.
// Without it, a grain held by two contacts can roll for ever about the axis
// through its two contact points: that motion strains no contact, so nothing
// in the paper's model dissipates it, and the equilibrium criterion (net
// force and kinetic energy) is never met.  See docs/model-choices.md.
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("zeta", "1", 0.98, 0.0, kUnbounded, "damping ratio ζ: fraction of the critical damping"),
    bool_param("clamp", false, "forbid an attractive elastic + viscous normal force"),
    real_param("zeta_roll", "1", 0.0, 0.0, kUnbounded,
               "NOT IN THE PAPER (0 = off): viscous moment against relative rotation, fraction of 2 sqrt(m* K_N) R*^2"),
};

class Viscous final : public ContactLaw {
 public:
  explicit Viscous(const ParamValues& p)
      : zeta_(p.real("zeta")), clamp_(p.flag("clamp")), zeta_roll_(p.real("zeta_roll")) {}

  unsigned roles() const override { return kRoleDamping; }
  unsigned needs() const override { return kQuantityKn | kQuantityFnElastic; }

  void compute(const ContactBatch& b) const override {
    for (std::size_t k = 0; k < b.n; ++k) {
      if (!(b.h[k] > 0.0)) continue;
      // dh/dt = −(v_j − v_i)·n
      const double hdot = -(b.dvx[k] * b.nx[k] + b.dvy[k] * b.ny[k] + b.dvz[k] * b.nz[k]);
      const double alpha = 2.0 * zeta_ * std::sqrt(b.mstar[k] * b.kn[k]);
      double fv = alpha * hdot;
      if (clamp_ && b.fn_elastic[k] + fv < 0.0) fv = -b.fn_elastic[k];
      b.fn[k] += fv;
      if (zeta_roll_ > 0.0) {
        const double aR = 2.0 * zeta_roll_ * std::sqrt(b.mstar[k] * b.kn[k]) * b.Rstar[k] * b.Rstar[k];
        b.mx[k] -= aR * b.wrx[k];
        b.my[k] -= aR * b.wry[k];
        b.mz[k] -= aR * b.wrz[k];
      }
    }
  }

 private:
  double zeta_;
  bool clamp_;
  double zeta_roll_;
};

}  // namespace

WETDEM_CONTACT_LAW("viscous", "1.0", "normal viscous damping at a fraction zeta of critical (optional clamp)", kParams,
                   Viscous)
