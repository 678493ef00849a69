// The automatic time step (TimeStepPolicy, system.hpp) against energy
// conservation: velocity Verlet conserves a shadow energy only at a step that
// does not follow the state, so the automatic dt must not breathe with the
// contacts.  An undamped wet pair bound by its meniscus bounces 20 times
// without gaining energy, and dry elastic collisions return e = 1, both at
// the error of velocity Verlet at a fixed step (which these bounds allow with
// some margin), not at the secular drift of a step that grows while a
// contact unloads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_law_helpers.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;  // dyadic: exact positions and deflections
constexpr double kL = 0x1p-9;
const Vec kX0{0.25 * kL, 0.5 * kL, 0.5 * kL};

void automatic(System& s, double fraction, double dt_max) {
  s.time_step.dt = 0.0;
  s.time_step.fraction = fraction;
  s.time_step.dt_max = dt_max;
  s.dt = dt_max;  // as a run starts (build_system.cpp)
  s.compute_forces();
}

struct Bounces {
  int contacts = 0;        ///< contacts after the first separation
  double worst = 0;        ///< max |E - E0| / (m* V^2 / 2) over the steps apart
  double last = 0;         ///< the same at the last step apart
  double dt_min = 0, dt_max = 0;
  long changes = 0;        ///< steps at which dt changed
  bool broke = false;
  long steps = 0;
};

// Two equal glass beads (a = 2 kR) touching at h = 0, undamped Hertz and a
// meniscus of 1e-3 a^3, approaching at V = V*; the escape speed is
// sqrt(2W/m*) = 1.09 V*, so at 1.0 V* the pair stays bound and bounces.
// E = kinetic + U_cap(D), with U_cap = F0 (D - sqrt(D^2 + c)) (eq. 2
// integrated), checked at every step the grains are apart.
Bounces bound_pair(double fraction, int n_bounces, double fixed_dt = 0) {
  const double a = 2 * kR, gamma = 0.0727, Vm = 1e-3 * a * a * a;
  const double E = 7e10, nu = 0.3;
  const double m = 2500 * M_PI * a * a * a / 6, mstar = 0.5 * m;
  const double F0 = M_PI * a * gamma, Dr = std::cbrt(Vm), c = 4 * Vm / (M_PI * a);
  const double V = std::sqrt(F0 * Dr / m);  // V*
  System s;
  test::setup(s, {kL, kL, kL}, {{kX0, kR, {0.5 * V, 0, 0}}, {kX0 + Vec{2 * kR, 0, 0}, kR, {-0.5 * V, 0, 0}}},
              {{"hertz", {{"E", E}, {"nu", nu}}}, {"capillary_maugis", {{"V_m", Vm}, {"gamma", gamma}}}}, 2500.0,
              0.2 * a);
  if (fixed_dt > 0) {
    s.dt = s.time_step.dt = fixed_dt;
    s.compute_forces();
  } else {
    automatic(s, fraction, 1e-6);  // the recipes' dt_max
  }
  auto U = [&](double D) { return D > 0 ? F0 * (D - std::sqrt(D * D + c)) : F0 * (D - std::sqrt(c)); };
  auto energy = [&](double D) {
    const Particles& P = s.particles;
    return 0.5 * m * (P.vx[0] * P.vx[0] + P.vx[1] * P.vx[1]) + U(D);
  };
  const double scale = 0.5 * mstar * V * V, E0 = energy(0.0);
  const long col = s.contacts.column("capillary_maugis.bridge");
  EXPECT_EQ(pair_result(s).h, 0.0);
  auto integ = test::make_verlet();
  Bounces b;
  bool apart = false;
  for (; b.steps < 20000000 && b.contacts < n_bounces; ++b.steps) {
    const double dt_before = s.dt;
    if (fixed_dt <= 0) s.update_time_step();
    if (b.steps > 0 && s.dt != dt_before) ++b.changes;
    b.dt_min = b.steps == 0 ? s.dt : std::min(b.dt_min, s.dt);
    b.dt_max = b.steps == 0 ? s.dt : std::max(b.dt_max, s.dt);
    integ->step(s);
    const long p = find_pair(s, 0, 1);
    if (p < 0 || s.contacts.history[col][p] == 0.0) {
      b.broke = true;
      break;
    }
    const double D = -pair_result(s).h;
    if (D > 0) {
      apart = true;
      b.last = std::abs(energy(D) - E0) / scale;
      b.worst = std::max(b.worst, b.last);
    } else if (apart) {
      apart = false;
      ++b.contacts;
    }
  }
  return b;
}

}  // namespace

// Velocity Verlet's own error on this pair, at a fixed step, wanders over
// the bounces (each contact's error depends on where in a step it starts):
// over 20 bounces up to 7e-3 of m* V*^2/2 at fixed steps 2.1e-8..3.4e-8 s
// (fractions 0.2..0.3), 3e-4 at 0.1, 5e-5 at 0.05.  A step that grows while
// the contact unloads gains energy at every bounce instead: 6.3e-2, 1.4e-2
// and 6.0e-3 at the fractions 0.2, 0.1 and 0.05.
TEST(TimeStep, UndampedBoundWetPairKeepsItsEnergyOver20Bounces) {
  for (double fraction : {0.05, 0.1, 0.2}) {
    const Bounces b = bound_pair(fraction, 20);
    std::printf("[time step] bound wet pair at fraction %.2f: %d bounces in %ld steps, dt %.4g..%.4g s (%ld changes), "
                "|dE|/(m*V*^2/2) worst %.2e, last %.2e%s\n",
                fraction, b.contacts, b.steps, b.dt_min, b.dt_max, b.changes, b.worst, b.last,
                b.broke ? ", ESCAPED" : "");
    EXPECT_FALSE(b.broke) << "fraction " << fraction;
    EXPECT_EQ(b.contacts, 20) << "fraction " << fraction;
    EXPECT_LE(b.worst, fraction <= 0.05 ? 1e-4 : fraction <= 0.1 ? 3e-3 : 1e-2) << "fraction " << fraction;
  }
}

// The automatic step adds nothing to Verlet's own error: within twice the
// worst of fixed steps spanning the automatic one's range.
TEST(TimeStep, BoundWetPairAsAccurateAsAtAFixedStep) {
  const Bounces a = bound_pair(0.2, 20);
  double worst_fixed = 0;
  for (double f : {0.0, 0.33, 0.67, 1.0}) {
    const Bounces b = bound_pair(0.2, 20, a.dt_min + f * (a.dt_max - a.dt_min));
    EXPECT_FALSE(b.broke);
    worst_fixed = std::max(worst_fixed, b.worst);
  }
  std::printf("[time step] bound wet pair, fraction 0.2: worst |dE| %.2e automatic, %.2e at fixed steps %.4g..%.4g s\n",
              a.worst, worst_fixed, a.dt_min, a.dt_max);
  EXPECT_LE(a.worst, 2 * worst_fixed);
}

namespace {

// A dry head-on collision from a gap (several phases of first touch within a
// step), automatic dt with no useful dt_max.
double worst_restitution_error(const Composition& laws, double fraction, const std::vector<double>& speeds) {
  double worst = 0;
  for (double gap : {0.001 * kR, 0.013 * kR, 0.037 * kR})
    for (double v : speeds) {
      System s;
      test::setup(s, {kL, kL, kL}, {{kX0, kR, {0.5 * v, 0, 0}}, {kX0 + Vec{2 * kR + gap, 0, 0}, kR, {-0.5 * v, 0, 0}}},
                  laws, 2500.0, 0.2 * kR);
      automatic(s, fraction, 1.0);
      auto integ = test::make_verlet();
      const Collision col = collide(s, *integ, 0.0);
      EXPECT_TRUE(col.separated) << "gap " << gap << " v " << v;
      worst = std::max(worst, std::abs(col.e - 1.0));
    }
  return worst;
}

}  // namespace

// Hertz: velocity Verlet at a fixed step returns e = 1 to 3e-5 at the
// fraction 0.1 and 2.2e-4 at 0.2 (worst over the phase of first touch, a
// reference integration); the automatic step must not add to it.
TEST(TimeStep, DryHertzCollisionsReturnEOne) {
  const Composition hertz{{"hertz", {{"E", 7e10}, {"nu", 0.3}}}};
  const double e1 = worst_restitution_error(hertz, 0.1, {0.01, 0.3, 3.0});
  const double e2 = worst_restitution_error(hertz, 0.2, {0.01, 0.3, 3.0});
  std::printf("[time step] dry Hertz collisions: worst |e - 1| %.2e at fraction 0.1, %.2e at 0.2\n", e1, e2);
  EXPECT_LE(e1, 1e-4);
  EXPECT_LE(e2, 5e-4);
}

// Linear: Verlet's error is of order (ω dt)^2 / 8 from the kink of the force
// at touch (1.2e-3 at 0.1, 4.3e-3 at 0.2 by the phase of first touch); below
// 1e-4 from fraction 0.025.
TEST(TimeStep, DryLinearCollisionsReturnEOne) {
  const Composition linear{{"linear", {{"K_N", 1e3}, {"mu", 0.3}}}};
  const double e1 = worst_restitution_error(linear, 0.02, {0.01, 0.3});
  const double e2 = worst_restitution_error(linear, 0.2, {0.01, 0.3});
  std::printf("[time step] dry linear collisions: worst |e - 1| %.2e at fraction 0.02, %.2e at 0.2\n", e1, e2);
  EXPECT_LE(e1, 1e-4);
  EXPECT_LE(e2, 5e-3);
}
