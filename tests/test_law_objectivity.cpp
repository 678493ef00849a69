// Objectivity of the incremental laws through the real kernel: a pair in contact
// carrying a tangential force, a rolling moment and a pivoting moment is turned
// rigidly (both grains spin with Ω and the pair orbits with Ω about its centre,
// no other motion).  |F_N|, |F_T|, |Γ_R|, |Γ_P| must not change, F_T and Γ_R
// must stay in the tangent plane and turn with the pair.
#include <gtest/gtest.h>

#include <cmath>

#include "test_law_helpers.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;
constexpr double kL = 0x1p-9;

struct Extremes {
  double fn = 0, ft = 0, mr = 0, mp = 0;  // largest relative changes of the magnitudes
  double ft_normal = 0, mr_normal = 0;    // largest out-of-plane parts (relative)
  double ft_dir = 0, mr_dir = 0;          // largest distance to the rigidly turned initial vectors (relative)
};

void turn_rigidly(const Composition& laws, const Vec& axis, Extremes& x) {
  const double h = 0x1p-24;
  const Vec c{0.5 * kL, 0.5 * kL, 0.5 * kL};
  const Vec n0 = (1.0 / std::sqrt(1 + 0.04 + 0.09)) * Vec{1, 0.2, -0.3};  // an oblique normal
  const Vec x00 = c - (kR - 0.5 * h) * n0, x10 = c + (kR - 0.5 * h) * n0;
  System s;
  test::setup(s, {kL, kL, kL}, {{x00, kR}, {x10, kR}}, laws, 2500.0, 0.2 * kR);
  s.dt = s.time_step.dt = 1e-9;
  s.compute_forces();
  // 1. build up F_T (sliding spin), Γ_R (opposite spins about a tangent axis) and
  //    Γ_P (opposite spins about n), all below their thresholds.
  const Vec t1 = (1.0 / norm(cross(n0, {0, 0, 1}))) * cross(n0, {0, 0, 1});
  const Vec t2 = cross(n0, t1);
  const Vec slide = 4e2 * t1 + 1e2 * t2, roll = -3e2 * t1 + 5e2 * t2, pivot = 6e2 * n0;
  for (int k = 0; k < 20; ++k) {
    place(s, 0, x00, {0, 0, 0}, slide + roll + pivot);
    place(s, 1, x10, {0, 0, 0}, slide - roll - pivot);
    s.compute_forces();
  }
  const PairResult a = pair_result(s);
  ASSERT_TRUE(a.in_range);
  ASSERT_EQ(a.state & (kSliding | kRolling), 0) << "the set-up must stay elastic";
  const Vec mp0 = dot(a.m, a.n) * a.n, mr0 = a.m - mp0;
  ASSERT_GT(norm(a.ft), 0.0);
  ASSERT_GT(norm(mr0), 0.0);
  ASSERT_GT(norm(mp0), 0.0);

  // 2. rigid rotation: a quarter turn about `axis` in 4000 steps.
  const Vec u = (1.0 / norm(axis)) * axis;
  const int steps = 4000;
  const double Omega = (0.5 * M_PI) / (steps * s.dt);
  const Vec W = Omega * u;
  for (int k = 1; k <= steps; ++k) {
    const double ang = Omega * s.dt * k;
    const Vec p0 = c + rotate(x00 - c, u, ang), p1 = c + rotate(x10 - c, u, ang);
    place(s, 0, p0, cross(W, p0 - c), W);
    place(s, 1, p1, cross(W, p1 - c), W);
    s.compute_forces();
    const PairResult b = pair_result(s);
    ASSERT_TRUE(b.in_range);
    const Vec mp = dot(b.m, b.n) * b.n, mr = b.m - mp;
    x.fn = std::max(x.fn, rel(b.fn, a.fn));
    x.ft = std::max(x.ft, rel(norm(b.ft), norm(a.ft)));
    x.mr = std::max(x.mr, rel(norm(mr), norm(mr0)));
    x.mp = std::max(x.mp, rel(norm(mp), norm(mp0)));
    const Vec f_all = b.f;  // the tangential part of the force must lie in the plane: f − fn n ⟂ n
    x.ft_normal = std::max(x.ft_normal, std::abs(dot(f_all - b.fn * b.n, b.n)) / norm(b.ft));
    x.mr_normal = std::max(x.mr_normal, std::abs(dot(mr, b.n)) / norm(mr));
    x.ft_dir = std::max(x.ft_dir, norm(b.ft - rotate(a.ft, u, ang)) / norm(a.ft));
    x.mr_dir = std::max(x.mr_dir, norm(mr - rotate(mr0, u, ang)) / norm(mr0));
    // the pivoting moment keeps its sign along the turned normal
    EXPECT_GT(dot(b.m, b.n) * dot(a.m, a.n), 0.0);
  }
}

void check(const char* name, const Composition& laws) {
  // about an axis perpendicular to n, about n itself (pure twist) and oblique
  const Vec n0{1, 0.2, -0.3};
  const Vec axes[] = {cross(n0, {0, 0, 1}), n0, {0.3, -0.5, 0.81}};
  for (const Vec& axis : axes) {
    Extremes x;
    turn_rigidly(laws, axis, x);
    std::printf(
        "[objectivity] %s: max rel. change |F_N| %.1e |F_T| %.1e |G_R| %.1e |G_P| %.1e; "
        "out of plane F_T %.1e G_R %.1e; direction error F_T %.1e G_R %.1e\n",
        name, x.fn, x.ft, x.mr, x.mp, x.ft_normal, x.mr_normal, x.ft_dir, x.mr_dir);
    EXPECT_LE(x.fn, 1e-6);
    EXPECT_LE(x.ft, 1e-6);
    EXPECT_LE(x.mr, 1e-6);
    EXPECT_LE(x.mp, 1e-6);
    EXPECT_LE(x.ft_normal, 1e-12);
    EXPECT_LE(x.mr_normal, 1e-12);
    // turned with the pair (first-order rotation about n: error ~ Ω dt per quarter turn)
    EXPECT_LE(x.ft_dir, 1e-3);
    EXPECT_LE(x.mr_dir, 1e-3);
  }
}

TEST(LawObjectivity, HertzMindlinRollingTurnRigidly) {
  check("hertz+mindlin+rolling_pivoting", {{"hertz", {{"E", 7e10}, {"nu", 0.3}}},
                                           {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
                                           {"rolling_pivoting", {{"K_R", 1e-5}, {"mu_R", 0.02 * 2 * kR}}}});
}

TEST(LawObjectivity, LinearRollingTurnRigidly) {
  const double KN = 4e9 * 2 * kR;  // paper's RR case
  check("linear+rolling_pivoting",
        {{"linear", {{"K_N", KN}, {"mu", 0.3}}},
         {"rolling_pivoting", {{"K_R", 2.5e-5 * KN * 4 * kR * kR}, {"mu_R", 0.02 * 2 * kR}}}});
}

}  // namespace
