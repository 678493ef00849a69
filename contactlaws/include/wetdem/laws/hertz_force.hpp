// wetdem/laws/hertz_force.hpp — the Hertz normal force and its tangent
// stiffness (MODEL.md §3, paper eq. 1), as a small stateless inline kernel
// used by the `hertz` law (and available to user laws and tests).
//
//   F_N^E = (4/3) E* sqrt(R*) h^(3/2),   K_N = dF_N^E/dh = 2 E* sqrt(R* h),
//   E* = E / (2 (1 − ν²))  (two grains of the same material).
#pragma once
#include <cmath>

namespace wetdem::laws {

/// Effective modulus of two grains of the same material, E/(2(1 − ν²)) (Pa).
inline double hertz_estar(double E, double nu) {
  return E / (2.0 * (1.0 - nu * nu));
}

struct HertzForce {
  double fn;  ///< elastic normal force F_N^E (N)
  double kn;  ///< tangent stiffness dF_N^E/dh (N/m)
};

/// Hertz force and stiffness at deflection h > 0 for effective radius Rstar.
inline HertzForce hertz_force(double estar, double Rstar, double h) {
  const double s = std::sqrt(Rstar * h);  // contact radius
  const double kn = 2.0 * estar * s;
  return {kn * h * (2.0 / 3.0), kn};  // (4/3) E* sqrt(R*) h^1.5 = (2/3) K_N h
}

}  // namespace wetdem::laws
