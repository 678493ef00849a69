// `rolling_pivoting` through the real kernel: below the threshold a relative
// rotation is resisted elastically, Γ = −K θ; beyond it the contact rolls
// (pivots) at the capped moment μ F_N^E exactly; reversal unloads elastically.
// Equal grains spinning in opposite senses: pure rolling / pivoting, no
// sliding of the contact points.  Grains are kinematic (1/m = 1/I = 0).
#include <gtest/gtest.h>

#include <cmath>

#include "test_law_helpers.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;
constexpr double kL = 0x1p-9;
constexpr double kKN = 4e9 * 2 * kR;  // paper: K_N/a = 4 GPa

// Grain 1 on top of grain 0 (n = +z), deflection h, both kinematic.
void stack(System& s, const Composition& laws, double h) {
  const Vec x0{0.5 * kL, 0.5 * kL, 0.25 * kL};
  test::setup(s, {kL, kL, kL}, {{x0, kR}, {x0 + Vec{0, 0, 2 * kR - h}, kR}}, laws, 2500.0, 0.2 * kR);
  make_kinematic(s, 0);
  make_kinematic(s, 1);
  s.dt = s.time_step.dt = 1e-9;
  s.compute_forces();
}

struct Case {
  const char* what;
  Vec axis;      // relative rotation axis (tangent: rolling, n: pivoting)
  double K;      // expected stiffness
  double limit;  // expected threshold μ F_N^E
};

void drive(const Composition& laws, double h, const Case& c) {
  System s;
  stack(s, laws, h);
  auto integ = test::make_verlet();
  const double theta_cap = c.limit / c.K;
  const double dtheta = theta_cap / 150.3;       // relative rotation per step
  const Vec w = (0.5 * dtheta / s.dt) * c.axis;  // w0 = +w, w1 = −w: ω0 − ω1 = 2w
  set_velocity(s, 0, {0, 0, 0}, w);
  set_velocity(s, 1, {0, 0, 0}, -1.0 * w);
  double worst_elastic = 0, worst_cap = 0;
  long k = 0;
  for (; k < 300; ++k) {
    integ->step(s);
    const PairResult r = pair_result(s);
    // pure rolling / pivoting: the contact points do not slide (up to the rounding of
    // l_i ω_i + l_j ω_j in the kernel), so the tangential force is negligible
    EXPECT_LE(kR * norm(r.ft), 1e-12 * c.limit);
    const double theta = dtheta * static_cast<double>(k + 1);
    const bool at_cap = (r.state & kRolling) != 0;
    if (c.K * theta < c.limit) {
      // elastic: Γ = −K θ along the rotation axis
      EXPECT_FALSE(at_cap) << c.what << " step " << k;
      const Vec expected = (-c.K * theta) * c.axis;
      EXPECT_LE(norm(r.m - expected) / norm(expected), 1e-9) << c.what << " step " << k;
      worst_elastic = std::max(worst_elastic, norm(r.m - expected) / norm(expected));
    } else {
      EXPECT_TRUE(at_cap) << c.what << " step " << k;
      EXPECT_LE(rel(norm(r.m), c.limit), 1e-12) << c.what << " step " << k;
      EXPECT_LE(norm(r.m + c.limit * c.axis), 1e-12 * c.limit);  // opposing the relative rotation
      worst_cap = std::max(worst_cap, rel(norm(r.m), c.limit));
    }
    // the kernel applies the opposite moment to j, and the moments are the only torques
    EXPECT_LE(norm(r.t0 - r.m), 1e-12 * c.limit);
    EXPECT_LE(norm(r.t1 + r.m), 1e-12 * c.limit);
  }
  // reverse: unloads elastically from the cap with the same stiffness
  set_velocity(s, 0, {0, 0, 0}, -1.0 * w);
  set_velocity(s, 1, {0, 0, 0}, w);
  for (int q = 1; q <= 100; ++q) {
    integ->step(s);
    const PairResult r = pair_result(s);
    const Vec expected = (-c.limit + c.K * dtheta * q) * c.axis;
    EXPECT_LE(norm(r.m - expected), 1e-9 * c.limit) << c.what << " unloading step " << q;
    EXPECT_FALSE(r.state & kRolling);
  }
  std::printf("[rolling] %s: elastic max rel. error %.1e, capped max rel. error %.1e\n", c.what, worst_elastic,
              worst_cap);
}

TEST(LawRolling, ElasticThenCappedRollingAndPivoting) {
  const double h = 0x1p-26, fe = kKN * h;
  const double KR = 2.5e-5 * kKN * 4 * kR * kR, muR = 0.02 * 2 * kR;  // the paper's RR values
  const Composition laws = {{"linear", {{"K_N", kKN}}}, {"rolling_pivoting", {{"K_R", KR}, {"mu_R", muR}}}};
  const Vec t = (1.0 / std::sqrt(2.0)) * Vec{1, -1, 0};
  drive(laws, h, {"rolling (linear)", t, KR, muR * fe});
  drive(laws, h, {"pivoting (linear)", {0, 0, 1}, KR, muR * fe});
  // unequal ratios: K_P = 0.4 K_R, μ_P = 2.5 μ_R
  const Composition ratios = {
      {"linear", {{"K_N", kKN}}},
      {"rolling_pivoting", {{"K_R", KR}, {"mu_R", muR}, {"K_P_over_K_R", 0.4}, {"mu_P_over_mu_R", 2.5}}}};
  drive(ratios, h, {"rolling (K_P/K_R = 0.4)", {0, 1, 0}, KR, muR * fe});
  drive(ratios, h, {"pivoting (K_P/K_R = 0.4, mu_P/mu_R = 2.5)", {0, 0, 1}, 0.4 * KR, 2.5 * muR * fe});
  // Hertz elasticity: the threshold is μ_R F_N^E with the Hertz force
  const Composition hz = {{"hertz", {{"E", 7e10}, {"nu", 0.3}}}, {"rolling_pivoting", {{"K_R", 1e-5}, {"mu_R", muR}}}};
  drive(hz, 0x1p-24, {"rolling (hertz)", {1, 0, 0}, 1e-5, muR * hertz_fn(7e10, 0.3, 0.5 * kR, 0x1p-24)});
}

TEST(LawRolling, ThresholdUsesTheElasticForceOnly) {
  // with a meniscus the threshold stays μ_R F_N^E (net normal force F_N^E − F0)
  const double h = 0x1p-30, fe = kKN * h;
  const double KR = 2.5e-5 * kKN * 4 * kR * kR, muR = 0.02 * 2 * kR;
  const double a = 2 * kR;
  const Composition laws = {{"linear", {{"K_N", kKN}}},
                            {"capillary_maugis", {{"V_m", 1e-3 * a * a * a}}},
                            {"rolling_pivoting", {{"K_R", KR}, {"mu_R", muR}}}};
  drive(laws, h, {"rolling with meniscus", {1, 0, 0}, KR, muR * fe});
}

TEST(LawRolling, MomentsConserveAngularMomentumInASmallSystem) {
  // 12 grains in a loose cluster with the RR composition, free dynamics: the
  // total linear and angular momentum (orbital + spin) stay constant.
  const double a = 2 * kR, KR = 2.5e-5 * kKN * a * a;
  const Composition laws = {{"linear", {{"K_N", kKN}, {"mu", 0.3}}},
                            {"viscous", {{"zeta", 0.3}}},
                            {"capillary_maugis", {{"V_m", 1e-3 * a * a * a}}},
                            {"rolling_pivoting", {{"K_R", KR}, {"mu_R", 0.02 * a}}}};
  std::vector<test::Grain> g;
  const Vec c{0.5 * kL, 0.5 * kL, 0.5 * kL};
  std::uint64_t seed = 7;
  auto uni = [&] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1p-53 - 0.5;
  };
  // a 3x2x2 block of touching grains (gap 1e-4 R) with random velocities and spins
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z) {
        const Vec p = c + (2.0002 * kR) * Vec{x - 1.0, y - 0.5, z - 0.5};
        g.push_back({p, kR, {0.1 * uni(), 0.1 * uni(), 0.1 * uni()}, {4e3 * uni(), 4e3 * uni(), 4e3 * uni()}});
      }
  System s;
  test::setup(s, {kL, kL, kL}, g, laws, 2500.0, 0.2 * kR);
  s.dt = s.time_step.dt = 2e-9;
  auto integ = test::make_verlet();
  auto momenta = [&](Vec& P, Vec& Lm) {
    P = {0, 0, 0};
    Lm = {0, 0, 0};
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
      const Vec x = test::unwrapped_position(s, k);
      const Vec p = s.particles.mass[k] * velocity(s, k);
      P = P + p;
      Lm = Lm + cross(x - c, p) + s.particles.inertia[k] * spin(s, k);
    }
  };
  Vec P0, L0;
  momenta(P0, L0);
  double Lscale = 0, Pscale = 0;  // largest sums of |momentum| seen
  auto scales = [&] {
    double l = 0, q = 0;
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
      q += s.particles.mass[k] * norm(velocity(s, k));
      l += s.particles.inertia[k] * norm(spin(s, k)) + s.particles.mass[k] * 2 * kR * norm(velocity(s, k));
    }
    Pscale = std::max(Pscale, q);
    Lscale = std::max(Lscale, l);
  };
  scales();
  std::size_t rolling = 0, touching = 0, sliding = 0;
  for (int k = 0; k < 20000; ++k) {
    integ->step(s);
    scales();
    touching += s.counts().touching;
    sliding += s.counts().sliding;
    for (std::size_t p = 0; p < s.contacts.size(); ++p) rolling += (s.contacts.state[p] & kRolling) ? 1 : 0;
  }
  Vec P1, L1;
  momenta(P1, L1);
  EXPECT_GT(touching, 20000u);
  EXPECT_GT(rolling, 0u) << "some contacts must reach the rolling threshold";
  EXPECT_GT(sliding, 0u);
  EXPECT_LE(norm(P1 - P0), 1e-12 * Pscale);
  EXPECT_LE(norm(L1 - L0), 1e-10 * Lscale);  // rounding accumulated over 20000 steps
  std::printf(
      "[rolling] 12 grains, 20000 steps: |dP|/P %.1e, |dL|/L %.1e; pair-steps touching %zu, sliding %zu, "
      "rolling %zu\n",
      norm(P1 - P0) / Pscale, norm(L1 - L0) / Lscale, touching, sliding, rolling);
}

}  // namespace
