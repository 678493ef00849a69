// Velocity Verlet for grains and cell (the built-in integrator).
//
// Grains follow the homogeneous-deformation (SLLOD-type) equations for the
// fluctuating velocity v' in a cell with strain rates ε̇_α = (dL_α/dt)/L_α:
//     m dv'/dt = F − m ε̇ ⊙ v',    ds/dt = v' ⊘ L,    I dω/dt = T,
// and the cell edges follow cell.hpp.  With these equations the total
//     K + U + Σ_α ½ M_c (dL_α/dt)² + P Ω
// is conserved for an undamped system under isotropic pressure P, since
// d(K + U)/dt = −Ω Σ_α ε̇_α σ_αα with σ of eq. 4 (tests/test_integrator.cpp).
// Velocity-dependent forces are evaluated with the half-step velocities.
#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "grain_kick.hpp"
#include "wetdem/integrator.hpp"
#include "wetdem/module.hpp"
#include "wetdem/system.hpp"

namespace wetdem {

namespace {

/// Grain loops are shared between the force loop's threads above this size
/// (each grain is updated by one thread with the same arithmetic: the result
/// does not depend on the thread count).
constexpr long kParallelGrains = 1024;

/// The first half kick and the drift in one pass over the grains:
/// v' += half (F/m − ε̇ ⊙ v'),  ω += half T/I,  then s += dt v' ⊘ L_mid with
/// the mid-step edges (the same arithmetic, per grain, as a kick followed by
/// a drift: the same bits).
void kick_drift_grains(System& s, double half, double dt) {
  Particles& P = s.particles;
  const Cell& c = s.cell;
  const double e0 = c.rate(0), e1 = c.rate(1), e2 = c.rate(2);
  double inv[3];
  for (int a = 0; a < 3; ++a) {
    const double Lmid = c.control[a] == AxisControl::Stress ? c.L[a] + 0.5 * dt * c.Ldot[a]
                                                             : c.L[a] * std::exp(0.5 * dt * c.strain_rate[a]);
    inv[a] = dt / Lmid;
  }
  const GrainArrays g(P);
  const long n = static_cast<long>(P.size());
  // each thread the grains of its share of the force loop (System::grain_share)
#pragma omp parallel num_threads(s.threads) if (s.threads > 1 && n >= kParallelGrains)
  {
#ifdef _OPENMP
    const auto [g0, g1] = s.grain_share(omp_get_thread_num(), omp_get_num_threads());
#else
    const auto [g0, g1] = s.grain_share(0, 1);
#endif
    const long k0 = static_cast<long>(g0), k1 = static_cast<long>(g1);
#pragma omp simd
    for (long k = k0; k < k1; ++k) {
      kick_grain(g, k, half, e0, e1, e2);
      g.sx[k] += inv[0] * g.vx[k];
      g.sy[k] += inv[1] * g.vy[k];
      g.sz[k] += inv[2] * g.vz[k];
    }
  }
}

class VelocityVerlet final : public Integrator {
 public:
  explicit VelocityVerlet(const ParamValues&) {}
  void step(System& s) override {
    if (!s.forces_valid) s.compute_forces();
    const double half = 0.5 * s.dt;
    kick_cell(s, half);
    kick_drift_grains(s, half, s.dt);
    drift_cell(s, s.dt);
    s.compute_forces_and_kick(half);  // forces, then the second half kick of the grains
    kick_cell(s, half);
    s.time += s.dt;
    ++s.step;
  }
};

}  // namespace

/// The built-in integrator's descriptor (found by the loader without a file).
const ModuleDescriptor* builtin_velocity_verlet() {
  static const ModuleDescriptor d{WETDEM_ABI_VERSION,
                                  ModuleKind::Integrator,
                                  "velocity_verlet",
                                  "1.0",
                                  "velocity Verlet for grains (SLLOD form in the deforming cell) and cell edges",
                                  nullptr,
                                  0,
                                  nullptr,
                                  nullptr,
                                  [](const ParamValues& p) -> Integrator* { return new VelocityVerlet(p); }};
  return &d;
}

}  // namespace wetdem
