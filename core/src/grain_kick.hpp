// The velocity-Verlet kick of one grain in the deforming cell (private to the
// kernel), and the first half kick with the drift: used by the force
// evaluation's passes over the grains (System::kick_drift_and_compute_forces_and_kick
// and compute_forces_and_kick, force_evaluation.cpp), so that every path gives the same bits.
#pragma once

#include "wetdem/particles.hpp"

namespace wetdem {

/// The raw arrays of the grain loops, non-aliasing (so that they vectorise).
struct GrainArrays {
  double* __restrict vx; double* __restrict vy; double* __restrict vz;
  double* __restrict wx; double* __restrict wy; double* __restrict wz;
  double* __restrict sx; double* __restrict sy; double* __restrict sz;
  const double* __restrict fx; const double* __restrict fy; const double* __restrict fz;
  const double* __restrict tx; const double* __restrict ty; const double* __restrict tz;
  const double* __restrict im; const double* __restrict ii;
  explicit GrainArrays(Particles& P)
      : vx(P.vx.data()), vy(P.vy.data()), vz(P.vz.data()), wx(P.wx.data()), wy(P.wy.data()), wz(P.wz.data()),
        sx(P.sx.data()), sy(P.sy.data()), sz(P.sz.data()), fx(P.fx.data()), fy(P.fy.data()), fz(P.fz.data()),
        tx(P.tx.data()), ty(P.ty.data()), tz(P.tz.data()), im(P.inv_mass.data()), ii(P.inv_inertia.data()) {}
};

/// Grain k with force (fx, fy, fz) and torque (tx, ty, tz):
/// v' += tau (F/m − ε̇ ⊙ v'),  ω += tau T/I.
inline void kick_grain(const GrainArrays& g, long k, double tau, double e0, double e1, double e2, double fx,
                       double fy, double fz, double tx, double ty, double tz) {
  g.vx[k] += tau * (fx * g.im[k] - e0 * g.vx[k]);
  g.vy[k] += tau * (fy * g.im[k] - e1 * g.vy[k]);
  g.vz[k] += tau * (fz * g.im[k] - e2 * g.vz[k]);
  g.wx[k] += tau * tx * g.ii[k];
  g.wy[k] += tau * ty * g.ii[k];
  g.wz[k] += tau * tz * g.ii[k];
}

/// Grain k with its stored force and torque.
inline void kick_grain(const GrainArrays& g, long k, double tau, double e0, double e1, double e2) {
  kick_grain(g, k, tau, e0, e1, e2, g.fx[k], g.fy[k], g.fz[k], g.tx[k], g.ty[k], g.tz[k]);
}

/// The first half kick and the drift of grains [k0, k1) in one pass:
/// v' += tau (F/m − ε̇ ⊙ v'),  ω += tau T/I,  then s_α += ds_α v'_α
/// (ds_α = dt / L_α at mid-step: the same arithmetic, per grain, as a kick
/// followed by a drift).
inline void kick_drift_grains(const GrainArrays& g, long k0, long k1, double tau, double e0, double e1, double e2,
                              double ds0, double ds1, double ds2) {
#pragma omp simd
  for (long k = k0; k < k1; ++k) {
    kick_grain(g, k, tau, e0, e1, e2);
    g.sx[k] += ds0 * g.vx[k];
    g.sy[k] += ds1 * g.vy[k];
    g.sz[k] += ds2 * g.vz[k];
  }
}

}  // namespace wetdem
