// `viscous` damping through the real kernel: restitution of a linear
// spring-dashpot against e = exp(−πζ/sqrt(1 − ζ²)), velocity independence of
// e for Hertz + viscous, and the clamp.
#include <gtest/gtest.h>

#include <cmath>

#include "test_law_helpers.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;
constexpr double kL = 0x1p-9;

// Two equal grains approaching at v along x.
void two_grains(System& s, const Composition& laws, double v) {
  const Vec x0{0.4 * kL, 0.5 * kL, 0.5 * kL};
  const Vec x1 = x0 + Vec{2 * kR + 1e-4 * kR, 0, 0};
  test::setup(s, {kL, kL, kL}, {{x0, kR, {0.5 * v, 0, 0}}, {x1, kR, {-0.5 * v, 0, 0}}}, laws, 2500.0, 0.2 * kR);
}

TEST(LawViscous, LinearRestitutionMatchesFormula) {
  const double KN = 4e9 * 2 * kR;  // paper: K_N/a = 4 GPa
  for (double zeta : {0.05, 0.2, 0.4, 0.6, 0.8, 0.9}) {
    System s;
    two_grains(s, {{"linear", {{"K_N", KN}}}, {"viscous", {{"zeta", zeta}}}}, 0.1);
    const double mstar = 0.5 * s.particles.mass[0];
    const double wd = std::sqrt(KN / mstar) * std::sqrt(1 - zeta * zeta);
    auto integ = test::make_verlet();
    // The dashpot sees the half-step velocities (velocity Verlet), a first-order
    // error in dt that matters when e is small: t_c/20000 keeps e within 0.7 % at ζ = 0.9.
    const Collision c = collide(s, *integ, (M_PI / wd) / 20000.0);
    ASSERT_TRUE(c.separated);
    const double e = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
    EXPECT_LE(rel(c.e, e), 0.01) << "zeta = " << zeta;
    // contact lasts half a damped period
    EXPECT_LE(rel(c.t_contact, M_PI / wd), 0.01) << "zeta = " << zeta;
    std::printf("[viscous] linear zeta = %.2f: e = %.6g (formula %.6g, rel. error %.1e), t_c rel. error %.1e\n", zeta,
                c.e, e, rel(c.e, e), rel(c.t_contact, M_PI / wd));
  }
}

TEST(LawViscous, HertzRestitutionIndependentOfVelocity) {
  for (double zeta : {0.1, 0.5}) {
    double e[3];
    const double v[3] = {0.01, 0.1, 1.0};
    for (int q = 0; q < 3; ++q) {
      System s;
      two_grains(s, {{"hertz", {{"E", 7e10}, {"nu", 0.3}}}, {"viscous", {{"zeta", zeta}}}}, v[q]);
      const double mstar = 0.5 * s.particles.mass[0], Rstar = 0.5 * kR, Es = 7e10 / (2 * (1 - 0.09));
      const double tc = 2.868 * std::pow(mstar * mstar / (Rstar * Es * Es * v[q]), 0.2);
      auto integ = test::make_verlet();
      const Collision c = collide(s, *integ, tc / 1000.0);
      ASSERT_TRUE(c.separated);
      e[q] = c.e;
      EXPECT_LT(e[q], 1.0);
    }
    const double emax = std::max({e[0], e[1], e[2]}), emin = std::min({e[0], e[1], e[2]});
    EXPECT_LE((emax - emin) / emin, 0.02) << "zeta = " << zeta;
    std::printf("[viscous] hertz zeta = %.2f: e(0.01, 0.1, 1 m/s) = %.6f %.6f %.6f, spread %.1e\n", zeta, e[0], e[1],
                e[2], (emax - emin) / emin);
  }
}

TEST(LawViscous, ClampKeepsNormalForceRepulsive) {
  for (bool clamp : {false, true}) {
    System s;
    two_grains(s, {{"hertz", {{"E", 7e10}, {"nu", 0.3}}}, {"viscous", {{"zeta", 0.9}, {"clamp", clamp}}}}, 0.5);
    auto integ = test::make_verlet();
    s.dt = s.time_step.dt = 2e-10;
    double fmin = 0.0;
    for (int k = 0; k < 20000; ++k) {
      integ->step(s);
      const PairResult r = pair_result(s);
      if (r.in_range && r.h > 0) fmin = std::min(fmin, r.fn);
    }
    if (clamp) {
      EXPECT_GE(fmin, 0.0);
    } else {
      EXPECT_LT(fmin, 0.0);  // without the clamp the dashpot pulls at the end of the contact
    }
  }
}

}  // namespace
