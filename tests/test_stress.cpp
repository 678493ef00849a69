// The stress tensor (eq. 4) against a hand computation.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

using namespace wetdem;

TEST(Stress, TwoOverlappingGrainsAcrossTheBoundaryWithVelocities) {
  // Grain 0 near x = 0, grain 1 near x = L: they touch through the boundary.
  const double L = 6.0, R0 = 0.5, R1 = 0.4, KN = 1234.5, rho = 1.7;
  const std::array<double, 3> x0{0.2, 3.0, 3.1}, x1{L - 0.55, 3.3, 2.95};
  System s;
  test::setup(s, {L, L, L},
              {{x0, R0, {0.3, -0.2, 0.1}}, {x1, R1, {-0.05, 0.4, 0.25}}},
              {{"linear", {{"K_N", KN}, {"mu", 0.0}}}}, rho, 0.1);
  s.compute_forces();
  ASSERT_EQ(s.counts().touching, 1u);
  // by hand: r_ij = x1 - x0 - L e_x (minimum image), n = r/|r|, F on 1 = K_N h n
  const double r[3] = {x1[0] - x0[0] - L, x1[1] - x0[1], x1[2] - x0[2]};
  const double d = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  const double h = R0 + R1 - d;
  ASSERT_GT(h, 0.0);
  const double F[3] = {KN * h * r[0] / d, KN * h * r[1] / d, KN * h * r[2] / d};
  const double m0 = rho * 4.0 / 3.0 * M_PI * R0 * R0 * R0, m1 = rho * 4.0 / 3.0 * M_PI * R1 * R1 * R1;
  const double v0[3] = {0.3, -0.2, 0.1}, v1[3] = {-0.05, 0.4, 0.25};
  const int ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
  const Sym3 sig = s.stress();
  const double omega = L * L * L;
  for (int c = 0; c < 6; ++c) {
    const int a = ab[c][0], b = ab[c][1];
    const double expect = (m0 * v0[a] * v0[b] + m1 * v1[a] * v1[b] + F[a] * r[b]) / omega;
    EXPECT_NEAR(sig[c], expect, 1e-12 * std::abs(expect) + 1e-15) << "component " << c;
  }
  // Repulsive contact: positive (compressive) diagonal virial.
  EXPECT_GT(s.virial()[0], 0.0);
  // Forces are equal and opposite.
  EXPECT_DOUBLE_EQ(s.particles.fx[0], -F[0]);
  EXPECT_DOUBLE_EQ(s.particles.fx[1], F[0]);
}

TEST(Stress, ChainOfThreeGrainsSumsPairContributionsAndScalesWithVolume) {
  // Three grains on a line along y, two contacts; σ_yy = Σ F r / Ω, others 0.
  const double Lx = 5, Ly = 8, Lz = 4.5, KN = 100.0;
  System s;
  test::setup(s, {Lx, Ly, Lz}, {{{2, 2, 2}, 0.5}, {{2, 2.9, 2}, 0.5}, {{2, 3.85, 2}, 0.5}},
              {{"linear", {{"K_N", KN}, {"mu", 0.0}}}}, 1.0, 0.0);
  s.compute_forces();
  ASSERT_EQ(s.counts().touching, 2u);
  const double expect = (KN * 0.1 * 0.9 + KN * 0.05 * 0.95) / (Lx * Ly * Lz);
  const Sym3 sig = s.stress();
  EXPECT_NEAR(sig[1], expect, 1e-13 * expect);
  for (int c : {0, 2, 3, 4, 5}) EXPECT_NEAR(sig[c], 0.0, 1e-15) << c;
  // The middle grain carries both forces: net force = K_N (0.1 - 0.05) along -y... on grain 1.
  EXPECT_NEAR(s.particles.fy[1], KN * 0.1 - KN * 0.05, 1e-12);
}
