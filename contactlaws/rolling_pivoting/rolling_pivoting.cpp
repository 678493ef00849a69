// `rolling_pivoting` — elastic–plastic rolling and pivoting resistance
// (MODEL.md §3; the paper's RR case, with linear contact elasticity):
//   dθ = (ω_i − ω_j) dt,  dθ_P = (dθ·n) n (pivoting),  dθ_R = dθ − dθ_P (rolling);
//   Γ_R += −K_R dθ_R,  |Γ_R| <= μ_R F_N^E   (a vector in the tangent plane)
//   Γ_P += −K_P dθ·n,  |Γ_P| <= μ_P F_N^E   (a scalar, the moment along n)
// The moment on i is Γ_R + Γ_P n (the kernel applies the opposite to j).
// Before its increment Γ_R is carried with the pair's rigid-body rotation
// like the tangential force (wetdem/laws/tangential_spring.hpp); Γ_P turns
// with n by construction.  The thresholds use the elastic normal force only.
// kRolling is set when either moment is at its threshold.
// Roles: rolling.  Needs fn_elastic (put the normal law before it).
// History: Γ_R (3 columns) and Γ_P, released when the contact opens (h <= 0).
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/laws/tangential_spring.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("K_R", "N*m/rad", NAN, 0.0, kUnbounded, "rolling stiffness (paper: K_R/(K_N a^2) = 2.5e-5)", true),
    real_param("K_P_over_K_R", "1", 1.0, 0.0, kUnbounded, "pivoting stiffness ratio K_P/K_R (paper: 1)"),
    real_param("mu_R", "m", NAN, 0.0, kUnbounded, "rolling friction length: |Gamma_R| <= mu_R F_N^E (paper: 0.02 a)"),
    real_param("mu_P_over_mu_R", "1", 1.0, 0.0, kUnbounded, "pivoting friction ratio mu_P/mu_R (paper: 1)"),
};

class RollingPivoting final : public ContactLaw {
 public:
  explicit RollingPivoting(const ParamValues& p)
      : kr_(p.real("K_R")),
        kp_(p.real("K_P_over_K_R") * kr_),
        mur_(p.real("mu_R")),
        mup_(p.real("mu_P_over_mu_R") * mur_) {}

  unsigned roles() const override { return kRoleRolling; }
  unsigned needs() const override { return kQuantityFnElastic; }
  std::vector<HistoryColumn> history() const override {
    // Γ_R (a moment on i) changes sign when i and j are exchanged; Γ_P does not:
    // the moment on i is Γ_P n, and both the moment and n change sign.
    return {{"mr_x", "N*m", true}, {"mr_y", "N*m", true}, {"mr_z", "N*m", true}, {"mp", "N*m", false}};
  }

  void compute(const ContactBatch& b) const override {
    double* hx = b.hist[0];
    double* hy = b.hist[1];
    double* hz = b.hist[2];
    double* hp = b.hist[3];
    const double dt = b.dt;
    for (std::size_t k = 0; k < b.n; ++k) {
      const std::uint32_t p = b.pair[k];
      if (!(b.h[k] > 0.0)) {  // open: both springs are released
        hx[p] = hy[p] = hz[p] = hp[p] = 0.0;
        continue;
      }
      const double nx = b.nx[k], ny = b.ny[k], nz = b.nz[k];
      const double fe = b.fn_elastic[k] > 0.0 ? b.fn_elastic[k] : 0.0;
      bool capped = false;

      // rolling: carried with the pair, incremented, capped
      laws::TangentialState g{hx[p], hy[p], hz[p]};
      const double wn = b.wmx[k] * nx + b.wmy[k] * ny + b.wmz[k] * nz;
      laws::turn_with_pair(g, nx, ny, nz, wn, dt);
      const double wrn = b.wrx[k] * nx + b.wry[k] * ny + b.wrz[k] * nz;
      g.fx -= kr_ * dt * (b.wrx[k] - wrn * nx);
      g.fy -= kr_ * dt * (b.wry[k] - wrn * ny);
      g.fz -= kr_ * dt * (b.wrz[k] - wrn * nz);
      const double rlim = mur_ * fe;
      const double g2 = g.fx * g.fx + g.fy * g.fy + g.fz * g.fz;
      if (g2 > rlim * rlim) {
        const double s = rlim / std::sqrt(g2);
        g.fx *= s;
        g.fy *= s;
        g.fz *= s;
        capped = true;
      }

      // pivoting: a scalar along n
      double mp = hp[p] - kp_ * dt * wrn;
      const double plim = mup_ * fe;
      if (mp > plim) {
        mp = plim;
        capped = true;
      } else if (mp < -plim) {
        mp = -plim;
        capped = true;
      }

      hx[p] = g.fx;
      hy[p] = g.fy;
      hz[p] = g.fz;
      hp[p] = mp;
      b.mx[k] += g.fx + mp * nx;
      b.my[k] += g.fy + mp * ny;
      b.mz[k] += g.fz + mp * nz;
      if (capped) b.flags[k] |= kRolling;
    }
  }

 private:
  double kr_, kp_, mur_, mup_;
};

}  // namespace

WETDEM_CONTACT_LAW("rolling_pivoting", "1.0",
                   "elastic-plastic rolling (K_R, mu_R F_N^E) and pivoting (K_P, mu_P F_N^E) moments", kParams,
                   RollingPivoting)
