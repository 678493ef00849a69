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

#include "wetdem/integrator.hpp"
#include "wetdem/module.hpp"
#include "wetdem/system.hpp"

namespace wetdem {

namespace {

/// The grains' first half kick and drift of the step, with the rates at its
/// start and the mid-step edges: v' += half (F/m − ε̇ ⊙ v'), ω += half T/I,
/// then s += dt v' ⊘ L_mid (done by the force evaluation's first pass over
/// the grains, System::kick_drift_and_compute_forces_and_kick).
System::KickDrift first_half(const Cell& c, double half, double dt) {
  System::KickDrift kd{half, {c.rate(0), c.rate(1), c.rate(2)}, {0.0, 0.0, 0.0}};
  for (int a = 0; a < 3; ++a) {
    const double Lmid = c.control[a] == AxisControl::Stress ? c.L[a] + 0.5 * dt * c.Ldot[a]
                                                             : c.L[a] * std::exp(0.5 * dt * c.strain_rate[a]);
    kd.ds[a] = dt / Lmid;
  }
  return kd;
}

class VelocityVerlet final : public Integrator {
 public:
  explicit VelocityVerlet(const ParamValues&) {}
  void step(System& s) override {
    if (!s.forces_valid) s.compute_forces();
    const double half = 0.5 * s.dt;
    kick_cell(s, half);
    const System::KickDrift kd = first_half(s.cell, half, s.dt);  // of the cell before its drift
    drift_cell(s, s.dt);
    // the grains' kick-drift, the forces, then their second half kick
    s.kick_drift_and_compute_forces_and_kick(kd, half);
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
