// The laws' history under the kernel's spatial renumbering: when grains are
// renumbered, pairs whose i and j are exchanged have their odd history columns
// negated (HistoryColumn::odd).  A system that sorts at every neighbour rebuild
// must then give the same forces and torques, per stable grain id, as one that
// never sorts — which checks each law's odd/even declarations (a force on j or
// a moment vector on i is odd; K_T, a meniscus flag, a moment component along n
// are even).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "test_law_helpers.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;
constexpr double kL = 0x1p-9;

std::size_t index_of(const System& s, std::int64_t id) {
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    if (s.particles.id[k] == id) return k;
  throw std::runtime_error("no grain with that id");
}

Vec force(const System& s, std::int64_t id) {
  const std::size_t k = index_of(s, id);
  return {s.particles.fx[k], s.particles.fy[k], s.particles.fz[k]};
}
Vec torque(const System& s, std::int64_t id) {
  const std::size_t k = index_of(s, id);
  return {s.particles.tx[k], s.particles.ty[k], s.particles.tz[k]};
}

// Two grains, id 0 above id 1 along z (so that the spatial sort puts id 1
// first and exchanges i and j), driven kinematically by id: sliding, rolling,
// pivoting and normal motion at once; neighbour rebuild at every step.  The
// sort is switched on after 40 steps, when the pair carries history.
void two_grains(const Composition& laws, int sort_interval, std::vector<Vec>& out, bool& swapped) {
  const double h = 0x1p-25;
  const Vec x1{0.5 * kL, 0.5 * kL, 0.3 * kL};
  const Vec x0 = x1 + Vec{0, 0, 2 * kR - h};
  System s;
  test::setup(s, {kL, kL, kL}, {{x0, kR}, {x1, kR}}, laws, 2500.0, 0.2 * kR);
  s.sort_interval = 0;
  make_kinematic(s, 0);
  make_kinematic(s, 1);
  s.dt = s.time_step.dt = 1e-9;
  auto integ = test::make_verlet();
  const Vec slide{300, -100, 0}, roll{-200, 400, 0}, pivot{0, 0, 700};
  for (int k = 0; k < 120; ++k) {
    if (k == 40) {  // history has formed: from now on, sort at every rebuild
      s.sort_interval = sort_interval;
      EXPECT_EQ(s.particles.id[0], 0);
    }
    const double vz = (k < 60 ? -1.0 : 1.0) * 0.2 * h / (60 * s.dt);  // load, then unload
    set_velocity(s, index_of(s, 0), {0, 0, 0.5 * vz}, slide + roll + pivot);
    set_velocity(s, index_of(s, 1), {0, 0, -0.5 * vz}, slide - roll - pivot);
    s.invalidate_neighbours();
    integ->step(s);
    for (std::int64_t id : {0, 1}) {
      out.push_back(force(s, id));
      out.push_back(torque(s, id));
    }
  }
  swapped = s.particles.id[0] == 1;
  const PairResult r = pair_result(s);
  EXPECT_GT(norm(r.ft), 0.0);
}

void compare(const char* name, const Composition& laws) {
  std::vector<Vec> plain, sorted;
  bool swapped_plain = false, swapped_sorted = false;
  two_grains(laws, 0, plain, swapped_plain);
  two_grains(laws, 1, sorted, swapped_sorted);
  EXPECT_FALSE(swapped_plain);
  ASSERT_TRUE(swapped_sorted) << "the spatial sort must have exchanged i and j";
  double scale_f = 0, scale_t = 0, worst_f = 0, worst_t = 0;
  for (std::size_t q = 0; q < plain.size(); ++q)
    (q % 2 ? scale_t : scale_f) = std::max(q % 2 ? scale_t : scale_f, norm(plain[q]));
  for (std::size_t q = 0; q < plain.size(); ++q) {
    const double d = norm(plain[q] - sorted[q]);
    if (q % 2)
      worst_t = std::max(worst_t, d / scale_t);
    else
      worst_f = std::max(worst_f, d / scale_f);
  }
  std::printf("[renumber] %s: sorted vs unsorted, max difference force %.1e, torque %.1e (relative)\n", name, worst_f,
              worst_t);
  EXPECT_LE(worst_f, 1e-12);
  EXPECT_LE(worst_t, 1e-12);
}

TEST(LawRenumber, OddHistoryColumnsFollowTheExchangeOfIAndJ) {
  const double a = 2 * kR;
  compare("hertz+mindlin+capillary_maugis+rolling_pivoting",
          {{"hertz", {{"E", 7e10}, {"nu", 0.3}}},
           {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
           {"capillary_maugis", {{"V_m", 1e-3 * a * a * a}}},
           {"rolling_pivoting", {{"K_R", 1e-5}, {"mu_R", 0.02 * a}}}});
  const double KN = 4e9 * a;
  compare("linear+viscous+capillary_maugis+rolling_pivoting",
          {{"linear", {{"K_N", KN}}},
           {"viscous", {{"zeta", 0.5}}},
           {"capillary_maugis", {{"V_m", 1e-3 * a * a * a}}},
           {"rolling_pivoting", {{"K_R", 2.5e-5 * KN * a * a}, {"mu_R", 0.02 * a}}}});
}

// A small wet system in free dynamics: sorted every rebuild or never, the
// trajectories (by id) agree to rounding over a short run.
TEST(LawRenumber, SortedAndUnsortedDynamicsAgree) {
  const Composition laws = {{"hertz", {{"E", 1e5}, {"nu", 0.3}}},
                            {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
                            {"viscous", {{"zeta", 0.3}}},
                            {"capillary_maugis", {{"V_m", 1e-3}, {"gamma", 1.0}}},
                            {"rolling_pivoting", {{"K_R", 0.05}, {"mu_R", 0.02}}}};
  std::map<std::int64_t, Vec> pos[2];
  double L = 6.0;
  for (int run = 0; run < 2; ++run) {
    std::vector<test::Grain> g = test::random_grains(120, L, 0.45, 0.55, 9, false);
    std::uint64_t seed = 5;
    auto uni = [&] {
      seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(seed >> 11) * 0x1p-53 - 0.5;
    };
    for (auto& q : g) q.v = {2 * uni(), 2 * uni(), 2 * uni()}, q.w = {uni(), uni(), uni()};
    System s;
    test::setup(s, {L, L, L}, g, laws, 1.0, 0.05);
    s.sort_interval = run;  // 0: never, 1: at every rebuild
    s.dt = s.time_step.dt = 1e-3;
    auto integ = test::make_verlet();
    for (int k = 0; k < 300; ++k) integ->step(s);
    EXPECT_GT(s.counts().touching, 10u);
    if (run == 1) {
      EXPECT_GT(s.neighbours.rebuilds(), 3);
    }
    for (std::size_t k = 0; k < s.particles.size(); ++k) pos[run][s.particles.id[k]] = test::unwrapped_position(s, k);
  }
  double worst = 0;
  for (const auto& [id, x] : pos[0]) {
    Vec d = pos[1][id] - x;
    for (int c = 0; c < 3; ++c) d[c] -= L * std::nearbyint(d[c] / L);  // wrapped at different rebuilds
    worst = std::max(worst, norm(d));
  }
  std::printf("[renumber] 120 grains, 300 steps: max position difference sorted/unsorted %.1e diameters\n", worst);
  EXPECT_LE(worst, 1e-9);
}

}  // namespace
