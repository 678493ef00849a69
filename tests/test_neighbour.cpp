// Neighbour list == brute force on random periodic configurations, also after
// the cell deformed and grains crossed the boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include "test_support.hpp"
#include "wetdem/random.hpp"

using namespace wetdem;

namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

/// Brute force: every pair with minimum-image distance < R_i + R_j + cut.
PairSet brute_force(const System& s, double cut) {
  PairSet out;
  const std::size_t n = s.particles.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto d = test::min_image(s, i, j);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (r < s.particles.radius[i] + s.particles.radius[j] + cut) out.insert({std::uint32_t(i), std::uint32_t(j)});
    }
  return out;
}

PairSet store_pairs(const System& s) {
  PairSet out;
  for (std::size_t p = 0; p < s.contacts.size(); ++p) out.insert({s.contacts.i[p], s.contacts.j[p]});
  return out;
}

PairSet evaluated_pairs(const System& s) {
  PairSet out;
  for (std::size_t p = 0; p < s.contacts.size(); ++p)
    if (s.contacts.state[p] & kInRange) out.insert({s.contacts.i[p], s.contacts.j[p]});
  return out;
}

void expect_sorted_unique(const System& s) {
  for (std::size_t p = 1; p < s.contacts.size(); ++p) {
    const auto a = std::make_pair(s.contacts.i[p - 1], s.contacts.j[p - 1]);
    const auto b = std::make_pair(s.contacts.i[p], s.contacts.j[p]);
    ASSERT_LT(a, b) << "store not sorted by (i, j) at " << p;
    ASSERT_LT(s.contacts.i[p], s.contacts.j[p]);
  }
}

struct Case {
  std::size_t n;
  std::array<double, 3> L;
  double rmin, rmax, skin;
};

class NeighbourVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(NeighbourVsBruteForce, ListEqualsBruteForceAtRebuildAndCoversAllInteractingPairsAfter) {
  const Case c = GetParam();
  System s;
  Rng rng(42 + c.n);
  std::vector<test::Grain> g;
  for (std::size_t k = 0; k < c.n; ++k)
    g.push_back({{c.L[0] * rng.uniform(), c.L[1] * rng.uniform(), c.L[2] * rng.uniform()},
                 c.rmin + (c.rmax - c.rmin) * rng.uniform()});
  test::setup(s, c.L, g, {{"linear", {{"K_N", 1.0}, {"mu", 0.0}}}}, 1.0, c.skin);
  s.dt = s.time_step.dt = 1.0;  // not integrating: positions are moved by hand below; a fixed dt
                                // keeps the list at the laws' range (no closing band)
  s.max_overlap_fraction = 1e9;  // random grains overlap: not a blow-up here
  s.compute_forces();
  expect_sorted_unique(s);
  EXPECT_EQ(store_pairs(s), brute_force(s, c.skin)) << "list at rebuild differs from brute force";
  EXPECT_EQ(evaluated_pairs(s), brute_force(s, 0.0));

  // Random displacements (crossing the boundaries) and cell deformation, in
  // small increments; after each, every pair within reach must be evaluated.
  long rebuilds = s.neighbours.rebuilds();
  for (int it = 0; it < 60; ++it) {
    const double amp = (it % 3 == 0 ? 0.2 : 0.03) * c.skin;
    for (std::size_t k = 0; k < c.n; ++k) {
      s.particles.sx[k] += amp * (2 * rng.uniform() - 1) / s.cell.L[0];
      s.particles.sy[k] += amp * (2 * rng.uniform() - 1) / s.cell.L[1];
      s.particles.sz[k] += amp * (2 * rng.uniform() - 1) / s.cell.L[2];
    }
    // shrink and shear-free stretch the cell by up to 1% per increment
    s.cell.L[0] *= 1.0 - 0.01 * rng.uniform();
    s.cell.L[1] *= 1.0 + 0.004 * (2 * rng.uniform() - 1);
    s.cell.L[2] *= 1.0 - 0.006 * rng.uniform();
    s.compute_forces();
    expect_sorted_unique(s);
    ASSERT_EQ(evaluated_pairs(s), brute_force(s, 0.0)) << "a pair within reach was missed at increment " << it;
    if (s.neighbours.rebuilds() != rebuilds) {
      ASSERT_EQ(store_pairs(s), brute_force(s, c.skin)) << "list after rebuild " << it;
      rebuilds = s.neighbours.rebuilds();
    }
  }
  EXPECT_GT(s.neighbours.rebuilds(), 3) << "the test should exercise several rebuilds";
}

INSTANTIATE_TEST_SUITE_P(Configurations, NeighbourVsBruteForce,
                         ::testing::Values(Case{400, {12, 12, 12}, 0.5, 0.5, 0.2},       // monodisperse, binned
                                           Case{600, {14, 9, 11}, 0.3, 0.7, 0.15},       // polydisperse, non-cubic
                                           Case{60, {4.5, 5, 6}, 0.4, 0.6, 0.3},         // all-pairs path (< 3 bins)
                                           Case{1500, {20, 20, 20}, 0.45, 0.55, 0.05}));  // thin skin

TEST(Neighbour, CriterionAccountsForCompressionOfTheCell) {
  // Two grains just outside the list cut-off; compressing the cell (no grain
  // displacement at all) brings them into contact: the list must be rebuilt.
  System s;
  const double L = 10.0;
  test::setup(s, {L, L, L}, {{{1, 5, 5}, 0.5}, {{3.3, 5, 5}, 0.5}}, {{"linear", {{"K_N", 1.0}}}}, 1.0, 0.2);
  s.compute_forces();
  ASSERT_EQ(s.contacts.size(), 0u);  // gap 1.3 > 1 + 0.2
  // Compress in 0.5% increments until the centres are closer than R_i + R_j;
  // the contact must be seen at the first increment where it exists.
  int k = 0;
  for (; k < 400; ++k) {
    s.cell.L[0] *= 0.995;
    s.compute_forces();
    const auto d = test::min_image(s, 0, 1);
    if (std::abs(d[0]) < 1.0) break;
    ASSERT_EQ(s.counts().touching, 0u);
  }
  ASSERT_LT(k, 400);
  EXPECT_EQ(s.counts().touching, 1u) << "contact missed: the list was not rebuilt for the cell's compression";
  EXPECT_GE(s.neighbours.rebuilds(), 2);
}

TEST(Neighbour, RefusesCellSmallerThanTwiceTheCutoff) {
  System s;
  test::setup(s, {2.0, 5.0, 5.0}, {{{0.5, 2, 2}, 0.5}, {{1.5, 3, 3}, 0.5}}, {{"linear", {{"K_N", 1.0}}}}, 1.0, 0.1);
  try {
    s.compute_forces();
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("minimum-image"), std::string::npos) << e.what();
  }
}

TEST(Neighbour, NonFinitePositionStopsTheStepNamingTheGrain) {
  // A diverged integration (NaN or inf) must be reported, not binned: casting
  // NaN to a bin index is undefined behaviour, and a NaN displacement compares
  // false with every threshold.
  System s;
  test::setup(s, {10, 10, 10}, {{{1, 5, 5}, 0.5}, {{3.3, 5, 5}, 0.5}}, {{"linear", {{"K_N", 1.0}}}}, 1.0, 0.2);
  s.compute_forces();
  s.particles.sy[1] = std::numeric_limits<double>::quiet_NaN();
  try {
    s.compute_forces();
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("grain " + std::to_string(s.particles.id[1]) + " has a non-finite position"), std::string::npos)
        << m;
  }
}

}  // namespace
