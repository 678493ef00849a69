// tests/test_hard_sphere_gas.cpp — Lubachevsky–Stillinger hard-sphere generator
// (protocols/prepare/hard_sphere_gas.*).
//
// Physical reference values used below:
//   * Steinhardt Q6 of a perfect FCC crystal (12 neighbours): 0.57452; simple
//     cubic (6 neighbours): 1/(2√2) = 0.35355.
//   * Carnahan–Starling contact value of the equilibrium hard-sphere fluid,
//     g(σ) = (1 − Φ/2)/(1 − Φ)³: 4.66 at Φ = 0.45.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "protocols/prepare/hard_sphere_gas.hpp"
#include "wetdem/random.hpp"

namespace {

using wetdem::prep::global_bond_order_q6;
using wetdem::prep::HardSphereGas;
using wetdem::prep::HardSphereGasOptions;
using wetdem::prep::make_hard_sphere_gas;
using wetdem::prep::min_gap_over_radius;

constexpr double kPi = 3.14159265358979323846;

HardSphereGas make(const std::vector<double>& radii, double phi, std::uint64_t seed = 1) {
  HardSphereGasOptions opt;
  opt.phi_target = phi;
  opt.seed = seed;
  return make_hard_sphere_gas(radii, opt);
}

std::vector<double> uniform_radii(int n, double lo, double hi, std::uint64_t seed) {
  wetdem::Rng rng(seed);
  std::vector<double> r(n);
  for (double& x : r) x = lo + (hi - lo) * rng.uniform();
  return r;
}

// Independent O(N²) check of the smallest gap: every pair in every one of the
// 27 periodic images (does not rely on the cell grid of the code under test).
double brute_force_min_gap(const HardSphereGas& g, const std::vector<double>& r) {
  const std::size_t n = r.size();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy)
          for (int sz = -1; sz <= 1; ++sz) {
            const double dx = g.x[j] - g.x[i] + sx * g.L;
            const double dy = g.y[j] - g.y[i] + sy * g.L;
            const double dz = g.z[j] - g.z[i] + sz * g.L;
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            best = std::min(best, (d - r[i] - r[j]) / std::min(r[i], r[j]));
          }
  return best;
}

void expect_valid_configuration(const HardSphereGas& g, const std::vector<double>& r, double phi) {
  ASSERT_EQ(g.x.size(), r.size());
  ASSERT_EQ(g.y.size(), r.size());
  ASSERT_EQ(g.z.size(), r.size());
  double volume = 0.0;
  for (double R : r) volume += 4.0 / 3.0 * kPi * R * R * R;
  EXPECT_NEAR(g.phi, phi, 1e-12 * phi);
  EXPECT_NEAR(volume / (g.L * g.L * g.L), phi, 1e-12 * phi);
  for (std::size_t i = 0; i < r.size(); ++i) {
    for (double c : {g.x[i], g.y[i], g.z[i]}) {
      ASSERT_GE(c, 0.0);
      ASSERT_LT(c, g.L);
    }
  }
  EXPECT_GT(g.events, 0);
}

// Pair statistics near contact (minimum image, O(N²)).
struct ContactStats {
  long near = 0;     // pairs with r < 1.2 (R_i + R_j)
  long touching = 0; // pairs with gap < 0.01 min(R_i, R_j)
  long shell = 0;    // pairs with σ ≤ r < 1.01 σ (σ = R_i + R_j)
};
ContactStats contact_stats(const HardSphereGas& g, const std::vector<double>& r) {
  ContactStats s;
  const std::size_t n = r.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double d2 = 0.0;
      for (double d : {g.x[j] - g.x[i], g.y[j] - g.y[i], g.z[j] - g.z[i]}) {
        d -= g.L * std::round(d / g.L);
        d2 += d * d;
      }
      const double d = std::sqrt(d2), sigma = r[i] + r[j];
      if (d < 1.2 * sigma) ++s.near;
      if (d - sigma < 0.01 * std::min(r[i], r[j])) ++s.touching;
      if (d < 1.01 * sigma) ++s.shell;
    }
  return s;
}

// The N = 2000, Φ0 = 0.45 configuration shared by the structure tests.
const HardSphereGas& dense_gas() {
  static const HardSphereGas g = make(std::vector<double>(2000, 1.0), 0.45, 2024);
  return g;
}

// ---------------------------------------------------------------------------
class NoOverlapMonodisperse : public ::testing::TestWithParam<double> {};

TEST_P(NoOverlapMonodisperse, N500) {
  const double phi = GetParam();
  const std::vector<double> r(500, 1.0);
  const HardSphereGas g = make(r, phi, 11);
  expect_valid_configuration(g, r, phi);
  const double gap = min_gap_over_radius(g, r);
  EXPECT_GE(gap, -1e-10);
  EXPECT_GE(gap, 0.0);  // the generator guarantees no overlap at all
  // The diagnostic agrees with an independent all-images brute force.
  // two computations of the same gap (FMA contraction may differ in the last bits)
  EXPECT_NEAR(gap, brute_force_min_gap(g, r), 1e-9 * std::abs(gap) + 1e-15);
}

INSTANTIATE_TEST_SUITE_P(HardSphereGas, NoOverlapMonodisperse, ::testing::Values(0.05, 0.30, 0.45));

TEST(HardSphereGas, NoOverlapPolydisperse) {
  const std::vector<double> r = uniform_radii(500, 0.8, 1.2, 5);
  const HardSphereGas g = make(r, 0.40, 3);
  expect_valid_configuration(g, r, 0.40);
  const double gap = min_gap_over_radius(g, r);
  EXPECT_GE(gap, 0.0);
  // two computations of the same gap (FMA contraction may differ in the last bits)
  EXPECT_NEAR(gap, brute_force_min_gap(g, r), 1e-9 * std::abs(gap) + 1e-15);
}

TEST(HardSphereGas, PhysicalUnitsAndDensestAllowedFraction) {
  // Radii in metres (a = 0.11 mm) and the largest supported Φ0.
  const std::vector<double> r = uniform_radii(400, 0.9 * 5.5e-5, 1.1 * 5.5e-5, 8);
  const HardSphereGas g = make(r, 0.55, 4);
  expect_valid_configuration(g, r, 0.55);
  EXPECT_GE(brute_force_min_gap(g, r), 0.0);
}

TEST(HardSphereGas, TinySystemsUseAllImages) {
  // Too small for a 3×3×3 cell grid: every pair is tested in all 27 images.
  for (int n : {1, 2, 5, 12}) {
    const std::vector<double> r(n, 1.0);
    const HardSphereGas g = make(r, 0.40, 9);
    ASSERT_EQ(g.x.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(g.phi, 0.40, 1e-12);
    if (n > 1) {
      EXPECT_GE(brute_force_min_gap(g, r), 0.0) << "n = " << n;
      EXPECT_GT(g.events, 0);
    }
  }
}

// ---------------------------------------------------------------------------
TEST(BondOrderQ6, PerfectFccCrystal) {
  // 4 × 4 × 4 conventional cells, touching spheres: lattice constant 2√2 R.
  const int m = 4;
  const double R = 0.5, a = 2.0 * std::sqrt(2.0) * R;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  HardSphereGas g;
  g.L = m * a;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        for (const auto& b : basis) {
          g.x.push_back((i + b[0]) * a);
          g.y.push_back((j + b[1]) * a);
          g.z.push_back((k + b[2]) * a);
        }
  const std::vector<double> r(g.x.size(), R);
  EXPECT_NEAR(global_bond_order_q6(g, r), 0.5745, 0.005);
  EXPECT_NEAR(min_gap_over_radius(g, r), 0.0, 1e-12);
}

TEST(BondOrderQ6, SimpleCubicCrystal) {
  const int m = 6;
  HardSphereGas g;
  g.L = m * 2.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        g.x.push_back(2.0 * i);
        g.y.push_back(2.0 * j);
        g.z.push_back(2.0 * k);
      }
  const std::vector<double> r(g.x.size(), 1.0);
  EXPECT_NEAR(global_bond_order_q6(g, r), 1.0 / (2.0 * std::sqrt(2.0)), 1e-9);
}

TEST(HardSphereGas, NoCrystallineOrder) {
  const std::vector<double> r(2000, 1.0);
  EXPECT_LT(global_bond_order_q6(dense_gas(), r), 0.1);  // FCC: 0.575
}

TEST(HardSphereGas, NearContactStructureIsThatOfTheEquilibriumFluid) {
  const std::vector<double> r(2000, 1.0);
  const ContactStats s = contact_stats(dense_gas(), r);
  ASSERT_GT(s.near, 0);
  // Fraction of near neighbours (r < 1.2σ) that almost touch (gap < 0.01 R).
  // Measured ≈ 0.037 at Φ0 = 0.45 (N = 2000…32000), as the equilibrium fluid
  // predicts: 0.5·24Φ g(σ)·0.005 ≈ 0.13 such pairs per sphere out of ≈ 3.3 near
  // pairs per sphere.  It is zero for a lattice or an RSA-like set of separated
  // spheres, and large (≳ 0.5, most neighbours in contact) for a jammed or
  // clustered packing; 0.10 is ~2.7× the fluid value, far above its scatter.
  const double fraction = static_cast<double>(s.touching) / static_cast<double>(s.near);
  EXPECT_GT(s.touching, 0);
  EXPECT_LT(fraction, 0.10);
  // Contact value: pairs in σ ≤ r < 1.01σ against an ideal gas, i.e. the mean
  // of g(r) over the shell, vs Carnahan–Starling g(σ) = 4.66 (the shell mean is
  // ~3 % lower as g decreases; ≈ 490 pairs).  Measured ratio over 8 seeds:
  // 0.97 ± 0.04.  Too fast a growth (γ = 0.3) gives 1.25…1.34, and a lattice or
  // an RSA-like set of separated spheres gives ~0.
  const double phi = 0.45, n = 2000.0, L = dense_gas().L;
  const double ideal = 0.5 * n * (n / (L * L * L)) * 4.0 / 3.0 * kPi * 8.0 * (std::pow(1.01, 3) - 1.0);
  const double g_contact = static_cast<double>(s.shell) / ideal;
  const double g_cs = (1.0 - phi / 2.0) / std::pow(1.0 - phi, 3);
  EXPECT_NEAR(g_contact / g_cs, 1.0, 0.15);
}

TEST(HardSphereGas, SpatiallyUniform) {
  const HardSphereGas& g = dense_gas();
  const double n = static_cast<double>(g.x.size());
  long count[8] = {0};
  for (std::size_t i = 0; i < g.x.size(); ++i) {
    const int o = (g.x[i] >= 0.5 * g.L) + 2 * (g.y[i] >= 0.5 * g.L) + 4 * (g.z[i] >= 0.5 * g.L);
    ++count[o];
  }
  const double sd = std::sqrt(n * (1.0 / 8.0) * (7.0 / 8.0));  // binomial
  for (long c : count) EXPECT_NEAR(static_cast<double>(c), n / 8.0, 5.0 * sd);
}

// ---------------------------------------------------------------------------
TEST(HardSphereGas, DeterministicForAGivenSeed) {
  const std::vector<double> r = uniform_radii(300, 0.8, 1.2, 1);
  const HardSphereGas a = make(r, 0.35, 42), b = make(r, 0.35, 42), c = make(r, 0.35, 43);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.L, c.L);  // L depends on the radii only
  EXPECT_NE(a.x, c.x);
  EXPECT_NE(a.y, c.y);
  EXPECT_NE(a.z, c.z);
}

TEST(HardSphereGas, GrowthRateOption) {
  const std::vector<double> r(300, 1.0);
  HardSphereGasOptions slow, fast;
  slow.phi_target = fast.phi_target = 0.40;
  slow.growth_rate = 0.01;
  fast.growth_rate = 0.1;
  const HardSphereGas a = make_hard_sphere_gas(r, slow), b = make_hard_sphere_gas(r, fast);
  // Collisions ∝ 1/γ.
  EXPECT_GT(a.events, 5 * b.events);
  EXPECT_GE(min_gap_over_radius(b, r), 0.0);
}

TEST(HardSphereGas, EventBoundThrows) {
  HardSphereGasOptions opt;
  opt.phi_target = 0.45;
  opt.max_events = 100;
  EXPECT_THROW(make_hard_sphere_gas(std::vector<double>(500, 1.0), opt), std::runtime_error);
}

TEST(HardSphereGas, BadInputThrows) {
  const std::vector<double> ok(100, 1.0);
  auto with_phi = [](double phi) {
    HardSphereGasOptions o;
    o.phi_target = phi;
    return o;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(make_hard_sphere_gas({}, with_phi(0.3)), std::invalid_argument);
  for (double bad : {0.0, -1.0, nan, inf}) {
    std::vector<double> r = ok;
    r[17] = bad;
    EXPECT_THROW(make_hard_sphere_gas(r, with_phi(0.3)), std::invalid_argument) << bad;
  }
  for (double phi : {0.0, -0.1, 0.5500001, 0.6, 1.0, nan})
    EXPECT_THROW(make_hard_sphere_gas(ok, with_phi(phi)), std::invalid_argument) << phi;
  HardSphereGasOptions o = with_phi(0.3);
  o.growth_rate = -0.01;
  EXPECT_THROW(make_hard_sphere_gas(ok, o), std::invalid_argument);
  o.growth_rate = nan;
  EXPECT_THROW(make_hard_sphere_gas(ok, o), std::invalid_argument);
  o = with_phi(0.3);
  o.max_events = -1;
  EXPECT_THROW(make_hard_sphere_gas(ok, o), std::invalid_argument);
  // A single sphere at Φ0 = 0.55 does not fit in its own periodic cell.
  EXPECT_THROW(make_hard_sphere_gas({1.0}, with_phi(0.55)), std::invalid_argument);
  // Default-constructed options (Φ0 = 0) are refused.
  EXPECT_THROW(make_hard_sphere_gas(ok, HardSphereGasOptions{}), std::invalid_argument);
  // Diagnostics refuse mismatched sizes.
  HardSphereGas g;
  g.L = 10.0;
  g.x = g.y = g.z = {1.0, 2.0};
  EXPECT_THROW(min_gap_over_radius(g, {1.0}), std::invalid_argument);
  EXPECT_THROW(global_bond_order_q6(g, {1.0}), std::invalid_argument);
}

}  // namespace
