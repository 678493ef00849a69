// `rolling_pivoting` — elastic–plastic rolling and pivoting resistance
// (docs/MODEL.md §3; the paper's RR case, with linear contact elasticity):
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

  // One branch-free simd loop (contact_batch.hpp).
  void compute(const ContactBatch& b) const override {
    const std::size_t n = b.n;
    const double dt = b.dt, kr = kr_, kp = kp_, mur = mur_, mup = mup_;
    const double* __restrict h = b.h;
    const double* __restrict bnx = b.nx;
    const double* __restrict bny = b.ny;
    const double* __restrict bnz = b.nz;
    const double* __restrict fel = b.fn_elastic;
    const double* __restrict wmx = b.wmx;
    const double* __restrict wmy = b.wmy;
    const double* __restrict wmz = b.wmz;
    const double* __restrict wrx = b.wrx;
    const double* __restrict wry = b.wry;
    const double* __restrict wrz = b.wrz;
    double* __restrict hx = b.hist[0];
    double* __restrict hy = b.hist[1];
    double* __restrict hz = b.hist[2];
    double* __restrict hp = b.hist[3];
    double* __restrict mx = b.mx;
    double* __restrict my = b.my;
    double* __restrict mz = b.mz;
    std::uint64_t* __restrict flags = b.flags;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const bool touch = h[k] > 0.0;  // open: both springs are released
      const double nx = bnx[k], ny = bny[k], nz = bnz[k];
      const double fe = fel[k] > 0.0 ? fel[k] : 0.0;

      // rolling: carried with the pair, incremented, capped
      laws::TangentialState g{hx[k], hy[k], hz[k]};
      const double wn = wmx[k] * nx + wmy[k] * ny + wmz[k] * nz;
      laws::turn_with_pair(g, nx, ny, nz, wn, dt);
      const double wrn = wrx[k] * nx + wry[k] * ny + wrz[k] * nz;
      g.fx -= kr * dt * (wrx[k] - wrn * nx);
      g.fy -= kr * dt * (wry[k] - wrn * ny);
      g.fz -= kr * dt * (wrz[k] - wrn * nz);
      const double rlim = mur * fe;
      const double g2 = g.fx * g.fx + g.fy * g.fy + g.fz * g.fz;
      const bool rcap = g2 > rlim * rlim;
      const double s = rlim / std::sqrt(g2);
      g.fx = rcap ? g.fx * s : g.fx;
      g.fy = rcap ? g.fy * s : g.fy;
      g.fz = rcap ? g.fz * s : g.fz;

      // pivoting: a scalar along n
      double mp = hp[k] - kp * dt * wrn;
      const double plim = mup * fe;
      const bool pcap_hi = mp > plim, pcap_lo = !pcap_hi & (mp < -plim);
      mp = pcap_hi ? plim : pcap_lo ? -plim : mp;
      const bool capped = rcap | pcap_hi | pcap_lo;

      hx[k] = touch ? g.fx : 0.0;
      hy[k] = touch ? g.fy : 0.0;
      hz[k] = touch ? g.fz : 0.0;
      hp[k] = touch ? mp : 0.0;
      mx[k] = touch ? mx[k] + (g.fx + mp * nx) : mx[k];
      my[k] = touch ? my[k] + (g.fy + mp * ny) : my[k];
      mz[k] = touch ? mz[k] + (g.fz + mp * nz) : mz[k];
      flags[k] |= (touch & capped) ? kRolling : 0;
    }
    if (b.energy != nullptr) {  // energy budget: |Γ_R|²/(2 K_R) + Γ_P²/(2 K_P)
      double* __restrict ur = b.energy[kEnergyRolling];
      const double hr = kr > 0.0 ? 0.5 / kr : 0.0, hpv = kp > 0.0 ? 0.5 / kp : 0.0;
#pragma omp simd
      for (std::size_t k = 0; k < n; ++k)
        ur[k] += (hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k]) * hr + hp[k] * hp[k] * hpv;
    }
  }

 private:
  double kr_, kp_, mur_, mup_;
};

}  // namespace

WETDEM_CONTACT_LAW("rolling_pivoting", "1.0",
                   "elastic-plastic rolling (K_R, mu_R F_N^E) and pivoting (K_P, mu_P F_N^E) moments", kParams,
                   RollingPivoting)
