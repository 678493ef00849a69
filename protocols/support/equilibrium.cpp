// The equilibrium criterion (see equilibrium.hpp).
#include "equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "support.hpp"

namespace wetdem::protocols {

EquilibriumTolerances EquilibriumTolerances::from(const ParamValues& p) {
  return {p.real("tol_force"), p.real("tol_moment"), p.real("tol_stress"), p.real("tol_kinetic")};
}

std::string EquilibriumResiduals::text(const EquilibriumTolerances& t) const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "F %.1e/%.0e  M %.1e/%.0e  sig %.1e/%.0e  Ek %.1e/%.0e", force, t.force, moment,
                t.moment, stress, t.stress, kinetic, t.kinetic);
  return buf;
}

double force_scale(const System& s, const Scales& sc) {
  double P = 0.0;
  int n = 0;
  for (int a = 0; a < 3; ++a)
    if (s.cell.control[a] == AxisControl::Stress) {
      P += s.cell.target_stress[a];
      ++n;
    }
  P = n ? P / n : pressure(s.stress());
  const double F0 = std::isfinite(sc.F0) ? sc.F0 : 0.0;
  return std::max(F0, std::abs(P) * sc.a * sc.a);
}

EquilibriumResiduals residuals(const System& s, const Scales& sc, const std::vector<char>* left_out) {
  const double F1 = force_scale(s, sc), a = sc.a;
  EquilibriumResiduals r;
  r.force = s.max_force() / F1;
  r.moment = s.max_torque() / (F1 * a);
  const Sym3 sig = s.stress();
  for (int ax = 0; ax < 3; ++ax)
    if (s.cell.control[ax] == AxisControl::Stress)
      r.stress = std::max(r.stress, std::abs(sig[ax] - s.cell.target_stress[ax]) / (F1 / (a * a)));
  // (iv) is on the grains' whole velocities: the fluctuations v' (kinetic_energy)
  // plus the affine field of the moving cell, whose mean over a cell filled
  // uniformly is (M/2) sum_a Ldot_a^2 <x_a^2>/L_a^2 = (M/24) sum_a Ldot_a^2.
  // Without it a cell swinging through its target would pass as equilibrated.
  double ldot2 = 0.0;
  for (int ax = 0; ax < 3; ++ax) ldot2 += s.cell.Ldot[ax] * s.cell.Ldot[ax];
  if (!left_out) {
    const double affine = s.total_mass() / 24.0 * ldot2;
    r.kinetic = (s.kinetic_energy() + affine) / static_cast<double>(s.particles.size()) / (F1 * a);
    return r;
  }
  const Particles& P = s.particles;
  double e = 0.0, m = 0.0;
  std::size_t n = 0;
  for (std::size_t g = 0; g < P.size(); ++g) {
    if ((*left_out)[g]) continue;
    e += 0.5 * P.mass[g] * (P.vx[g] * P.vx[g] + P.vy[g] * P.vy[g] + P.vz[g] * P.vz[g]) +
         0.5 * P.inertia[g] * (P.wx[g] * P.wx[g] + P.wy[g] * P.wy[g] + P.wz[g] * P.wz[g]);
    m += P.mass[g];
    ++n;
  }
  r.kinetic = n ? (e + m / 24.0 * ldot2) / static_cast<double>(n) / (F1 * a) : 0.0;
  return r;
}

}  // namespace wetdem::protocols
