// wetdem/energy.hpp — the energy budget of a run (docs/energy.md).
//
// When System::set_energy_budget(true), every step (an evaluation with an
// integrator's hooks, System::compute_forces(StepHooks&)) accounts for
//   W_ext = the work of the external stress on the cell (−P dΩ on the stress
//           axes, −σ_αα Ω/L_α dL_α on the strain-rate axes; > 0 when it
//           compresses the sample),
//   K     = the grains' kinetic energy (translation of the fluctuating
//           velocities v′, rotation) and the cell's, ½ M_c Σ (dL_α/dt)² over
//           the stress axes,
//   U     = the energy stored in the pairs, as the laws report it
//           (ContactBatch::energy: normal, tangential, rolling, capillary),
//   D     = the energy dissipated, by mechanism: each law's work on the grains,
//           measured by the kernel over each step (the trapezoid of the law's
//           force and torques over dt times the velocities the evaluation
//           sees: the step's displacements and rotations under velocity
//           Verlet, to first order under Gear), minus the change of the
//           energy the law stores, is the law's dissipation, and goes to the
//           term of its role (dissipation_term); a purely elastic law's is
//           the integration error (numerical).
// so that W_ext = ΔK + ΔU + ΣD + residual, the residual being the part of the
// integrator that no law sees (the O(dt²) difference between the kinetic
// energy at whole steps and the work, and the cell's coupling).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "wetdem/contact_batch.hpp"

namespace wetdem {

/// Terms of the dissipated energy.
enum DissipationTerm : unsigned {
  kDissipationDamping = 0,    ///< viscous forces and moments (role damping)
  kDissipationFriction = 1,   ///< Coulomb slip (role tangential)
  kDissipationRolling = 2,    ///< rolling and pivoting thresholds (role rolling)
  kDissipationCapillary = 3,  ///< menisci broken at D_r (role cohesion)
  kDissipationNumerical = 4,  ///< work of an elastic law not stored (integration error)
  kDissipationCell = 5,       ///< the cell's viscosity η_c
  kDissipationTerms = 6,
};

/// The term a law's dissipation goes to, from its roles (LawRole): damping,
/// then tangential, rolling, cohesion; a normal law alone: numerical.
unsigned dissipation_term(unsigned roles);
/// The same for the work of its normal force and its normal elastic energy:
/// a normal law's goes to numerical (a linear or Hertz spring dissipates
/// nothing), then damping, cohesion, dissipation_term().
unsigned dissipation_term_normal(unsigned roles);

struct EnergyBudget {
  // -- the state after the last step (J) --
  double K_translation = 0.0;  ///< Σ ½ m v′²
  double K_rotation = 0.0;     ///< Σ ½ I ω²
  double K_cell = 0.0;         ///< ½ M_c Σ (dL_α/dt)² over the stress axes
  std::array<double, kEnergyTerms> U{};  ///< stored in the pairs, by EnergyTerm
  // -- since the last reset (J) --
  double W_external = 0.0;
  std::array<double, kDissipationTerms> D{};  ///< by DissipationTerm
  double E_start = 0.0;  ///< K + K_cell + U at the reset
  // -- bookkeeping of the integration --
  std::vector<double> U_law;          ///< stored energy of each law's normal part (2l) and rest (2l + 1) at the last evaluation
  std::array<double, 3> L{};          ///< cell edges at the last step
  std::array<double, 3> g{};          ///< −σ_ext,α Ω/L_α at the last step (N)
  std::array<double, 3> Ldot{};       ///< cell edge rates at the last step

  double kinetic() const { return K_translation + K_rotation + K_cell; }
  double stored() const { return U[0] + U[1] + U[2] + U[3]; }
  double dissipated() const;
  /// W_ext − (K + U − E_start) − ΣD: zero but for the integrator's own error.
  double residual() const { return W_external - (kinetic() + stored() - E_start) - dissipated(); }
  /// The energy that went through the budget, to make the residual relative:
  /// max(|E_start|, |K + U|) + |W_ext| + ΣD.
  double scale() const;

  /// Table columns (in J), in the order of values().
  static const std::vector<std::string>& column_names();
  std::vector<double> values() const;
  /// All the state, for checkpoints.
  std::vector<double> save() const;
  /// Throws std::invalid_argument on a vector of the wrong size.
  void load(const std::vector<double>& v);
};

}  // namespace wetdem
