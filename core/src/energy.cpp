// The energy budget (wetdem/energy.hpp, docs/energy.md): the chunks' sums of
// the force evaluation combined in chunk order, and each step's kinetic
// energies, external work and cell dissipation.
#include "wetdem/energy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "system_impl.hpp"
#include "wetdem/contact_law.hpp"
#include "wetdem/system.hpp"

namespace wetdem {

unsigned dissipation_term_normal(unsigned roles) {
  if (roles & kRoleNormal) return kDissipationNumerical;
  if (roles & kRoleDamping) return kDissipationDamping;
  if (roles & kRoleCohesion) return kDissipationCapillary;
  return dissipation_term(roles);
}

unsigned dissipation_term(unsigned roles) {
  if (roles & kRoleDamping) return kDissipationDamping;
  if (roles & kRoleTangential) return kDissipationFriction;
  if (roles & kRoleRolling) return kDissipationRolling;
  if (roles & kRoleCohesion) return kDissipationCapillary;
  return kDissipationNumerical;
}

double EnergyBudget::dissipated() const {
  double d = 0.0;
  for (double x : D) d += x;
  return d;
}

double EnergyBudget::scale() const {
  return std::max(std::fabs(E_start), std::fabs(kinetic() + stored())) + std::fabs(W_external) + dissipated();
}

const std::vector<std::string>& EnergyBudget::column_names() {
  static const std::vector<std::string> names = {
      "W_ext",     "K_trans",   "K_rot",      "K_cell",      "U_normal",    "U_tangential", "U_rolling",
      "U_capillary", "D_damping", "D_friction", "D_rolling", "D_capillary", "D_numerical", "D_cell",
      "E_residual"};
  return names;
}

std::vector<double> EnergyBudget::values() const {
  return {W_external, K_translation, K_rotation, K_cell, U[0], U[1], U[2], U[3],
          D[0],       D[1],          D[2],       D[3],   D[4], D[5], residual()};
}

std::vector<double> EnergyBudget::save() const {
  std::vector<double> v = {K_translation, K_rotation, K_cell, W_external, E_start};
  v.insert(v.end(), U.begin(), U.end());
  v.insert(v.end(), D.begin(), D.end());
  v.insert(v.end(), L.begin(), L.end());
  v.insert(v.end(), g.begin(), g.end());
  v.insert(v.end(), Ldot.begin(), Ldot.end());
  v.insert(v.end(), U_law.begin(), U_law.end());
  return v;
}

void EnergyBudget::load(const std::vector<double>& v) {
  constexpr std::size_t fixed = 5 + kEnergyTerms + kDissipationTerms + 9;
  if (v.size() < fixed) throw std::invalid_argument("energy budget: " + std::to_string(v.size()) + " values");
  std::size_t k = 0;
  K_translation = v[k++];
  K_rotation = v[k++];
  K_cell = v[k++];
  W_external = v[k++];
  E_start = v[k++];
  for (double& x : U) x = v[k++];
  for (double& x : D) x = v[k++];
  for (double& x : L) x = v[k++];
  for (double& x : g) x = v[k++];
  for (double& x : Ldot) x = v[k++];
  U_law.assign(v.begin() + static_cast<long>(k), v.end());
}

namespace {

/// −σ_ext,α Ω/L_α of each axis (N): P on the stress axes, σ_αα on the others.
std::array<double, 3> external_force(const System& s) {
  const Cell& c = s.cell;
  const Sym3 sigma = s.stress();
  std::array<double, 3> g{};
  for (int a = 0; a < 3; ++a) {
    const double area = c.volume() / c.L[a];
    g[a] = -(c.control[a] == AxisControl::Stress ? c.target_stress[a] : sigma[a]) * area;
  }
  return g;
}

void kinetic(const System& s, EnergyBudget& e) {
  const Particles& p = s.particles;
  double kt = 0.0, kr = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    kt += p.mass[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
    kr += p.inertia[k] * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
  }
  double kc = 0.0;
  for (int a = 0; a < 3; ++a)
    if (s.cell.control[a] == AxisControl::Stress) kc += s.cell.Ldot[a] * s.cell.Ldot[a];
  e.K_translation = 0.5 * kt;
  e.K_rotation = 0.5 * kr;
  e.K_cell = 0.5 * s.cell.mass * kc;
}

}  // namespace

void System::collect_energy(bool step) {
  Impl& I = *impl_;
  const std::size_t nl = 2 * I.laws_.size();  // each law's normal force, and the rest
  std::vector<double> W(nl, 0.0), U(nl, 0.0);
  std::array<double, kEnergyTerms> Ut{};
  const std::size_t nchunks = I.chunks_.size();
  for (std::size_t c = 0; c < nchunks; ++c) {
    const detail::EnergyChunk& e = I.energy_chunks_[c];
    for (std::size_t l = 0; l < nl && l < e.W.size(); ++l) {
      W[l] += e.W[l];
      U[l] += e.U[l];
    }
    for (unsigned t = 0; t < kEnergyTerms; ++t) Ut[t] += e.Ut[t];
  }
  EnergyBudget& b = I.energy;
  const bool first = b.U_law.size() != nl;
  if (first) b.U_law.assign(nl, 0.0);
  double jump = 0.0;  // the stored energy's change not made by a step (a set-up change)
  for (std::size_t l = 0; l < nl; ++l) {
    const double dU = U[l] - b.U_law[l];
    const unsigned roles = I.laws_[l / 2].law->roles();
    if (step)
      b.D[l % 2 == 0 ? dissipation_term_normal(roles) : dissipation_term(roles)] -= W[l] + dU;
    else
      jump += dU;
    b.U_law[l] = U[l];
  }
  b.U = Ut;
  b.E_start += jump;
  if (first) reset_energy_budget();
}

void System::reset_energy_budget() {
  EnergyBudget& b = impl_->energy;
  kinetic(*this, b);
  b.W_external = 0.0;
  b.D = {};
  b.E_start = b.kinetic() + b.stored();
  b.L = cell.L;
  b.g = external_force(*this);
  b.Ldot = cell.Ldot;
}

void System::account_energy_step() {
  EnergyBudget& b = impl_->energy;
  const std::array<double, 3> g = external_force(*this);
  for (int a = 0; a < 3; ++a) {
    const double dL = cell.L[a] - b.L[a];
    b.W_external += 0.5 * (b.g[a] + g[a]) * dL;
    // the viscous force of the cell's two half kicks, −η dL/dt at the step's
    // start and at its middle (velocity Verlet's), over dL
    if (cell.control[a] == AxisControl::Stress && dt > 0.0)
      b.D[kDissipationCell] += cell.viscosity * 0.5 * (b.Ldot[a] + dL / dt) * dL;
  }
  b.L = cell.L;
  b.g = g;
  b.Ldot = cell.Ldot;
  kinetic(*this, b);
}

}  // namespace wetdem
