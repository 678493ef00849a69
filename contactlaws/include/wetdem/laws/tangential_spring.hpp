// wetdem/laws/tangential_spring.hpp — the incremental elastic–frictional
// tangential force (MODEL.md §3), as a small stateless inline kernel shared by
// the `linear` and `mindlin` laws (and available to user laws).
//
//   dF_T = −K_T du_T        (force on j; du_T = tangential relative displacement
//                            of the contact points of j with respect to i)
//   |F_T| <= μ F_N^E        (Coulomb on the elastic normal force only)
//
// Objectivity: before the increment, the stored F_T is carried along with the
// pair's rigid-body motion — projected onto the current tangent plane with its
// magnitude kept, then turned about n by the mean spin (ω_i + ω_j)/2 · n dt
// (Kuhn & Bagi 2004).  The magnitude is kept exactly; the direction follows a
// rigid rotation to first order in the rotation per step (1.4e-4 rad drift
// over a quarter turn in 4000 steps, tests/test_law_objectivity.cpp).
#pragma once
#include <cmath>

namespace wetdem::laws {

struct TangentialState {
  double fx, fy, fz;  ///< elastic tangential force on j (N), in the tangent plane
};

/// Turns `f` with the pair (see file comment).  n: current unit normal,
/// wn: mean spin about n (rad/s), dt: time step.
inline void turn_with_pair(TangentialState& f, double nx, double ny, double nz, double wn, double dt) {
  const double mag2 = f.fx * f.fx + f.fy * f.fy + f.fz * f.fz;
  if (mag2 == 0.0) return;
  // 1. projection on the current tangent plane, magnitude kept.
  const double fn = f.fx * nx + f.fy * ny + f.fz * nz;
  double tx = f.fx - fn * nx, ty = f.fy - fn * ny, tz = f.fz - fn * nz;
  // 2. rotation about n by θ = wn dt (first order, then magnitude restored).
  const double th = wn * dt;
  const double rx = tx + th * (ny * tz - nz * ty);
  const double ry = ty + th * (nz * tx - nx * tz);
  const double rz = tz + th * (nx * ty - ny * tx);
  const double r2 = rx * rx + ry * ry + rz * rz;
  if (r2 == 0.0) {
    f = {0.0, 0.0, 0.0};
    return;
  }
  const double s = std::sqrt(mag2 / r2);
  f = {rx * s, ry * s, rz * s};
}

/// Adds the elastic increment −K_T v_t dt, v_t the tangential part of the
/// contact-point velocity vc, then enforces Coulomb with threshold μ F_N^E.
/// Returns true when the force is on the Coulomb cone (sliding).
inline bool increment_and_slide(TangentialState& f, double nx, double ny, double nz, double vcx, double vcy,
                                double vcz, double kt, double dt, double mu, double fn_elastic) {
  const double vn = vcx * nx + vcy * ny + vcz * nz;
  f.fx -= kt * dt * (vcx - vn * nx);
  f.fy -= kt * dt * (vcy - vn * ny);
  f.fz -= kt * dt * (vcz - vn * nz);
  const double limit = mu * (fn_elastic > 0.0 ? fn_elastic : 0.0);
  const double mag2 = f.fx * f.fx + f.fy * f.fy + f.fz * f.fz;
  if (mag2 > limit * limit) {
    const double s = mag2 > 0.0 ? limit / std::sqrt(mag2) : 0.0;
    f.fx *= s;
    f.fy *= s;
    f.fz *= s;
    return true;
  }
  return false;
}

}  // namespace wetdem::laws
