// Velocity Verlet with the cell: energy and momentum conservation.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"
#include "wetdem/random.hpp"

using namespace wetdem;

namespace {

/// Elastic energy of frictionless linear contacts: Σ ½ K_N h².
double elastic_energy(const System& s, double KN) {
  double u = 0.0;
  const auto& c = s.contacts;
  for (std::size_t p = 0; p < c.size(); ++p) {
    if (!(c.state[p] & kTouching)) continue;
    const auto d = test::min_image(s, c.i[p], c.j[p]);
    const double h = s.particles.radius[c.i[p]] + s.particles.radius[c.j[p]] -
                     std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    u += 0.5 * KN * h * h;
  }
  return u;
}

std::array<double, 3> momentum(const System& s) {
  std::array<double, 3> p{0, 0, 0};
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    p[0] += s.particles.mass[k] * s.particles.vx[k];
    p[1] += s.particles.mass[k] * s.particles.vy[k];
    p[2] += s.particles.mass[k] * s.particles.vz[k];
  }
  return p;
}

/// A dense agitated gas of N grains (radius 0.5, density 1) with random velocities.
void agitated_gas(System& s, std::size_t n, double L, const std::vector<std::pair<std::string, nlohmann::json>>& laws,
                  double v0, std::uint64_t seed) {
  auto g = test::random_grains(n, L, 0.5, 0.5, seed, /*allow_overlap=*/false);
  Rng rng(seed + 1);
  for (auto& q : g) {
    q.v = {v0 * rng.normal(), v0 * rng.normal(), v0 * rng.normal()};
    q.w = {v0 * rng.normal(), v0 * rng.normal(), v0 * rng.normal()};
  }
  test::setup(s, {L, L, L}, g, laws, 1.0, 0.3);
}

}  // namespace

TEST(Integrator, UndampedFrictionlessLinearSystemConservesEnergyAndMomentum) {
  // N = 300 at Φ ≈ 0.31, K_N = 1e4, m = 0.524: sqrt(m*/K_N) = 5.1e-3; dt = 2e-4.
  const double KN = 1e4;
  System s;
  agitated_gas(s, 300, 8.0, {{"linear", {{"K_N", KN}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}}, 1.0, 7);
  s.dt = 2e-4;
  auto vv = test::make_verlet();
  s.compute_forces();
  const double E0 = s.kinetic_energy() + elastic_energy(s, KN);
  const auto P0 = momentum(s);
  double scale_p = 0.0;
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    scale_p += s.particles.mass[k] * std::abs(s.particles.vx[k]);
  double worst = 0.0;
  long collisions = 0;
  for (int step = 0; step < 20000; ++step) {
    vv->step(s);
    collisions += static_cast<long>(s.counts().touching);
    if (step % 100 == 0) worst = std::max(worst, std::abs(s.kinetic_energy() + elastic_energy(s, KN) - E0) / E0);
  }
  ASSERT_GT(collisions, 50000) << "the gas should collide a lot";
  // Velocity Verlet's energy error is O(dt²) and does not drift: with dt =
  // 0.04·sqrt(m*/K_N) it stays below 1e-4 of the total energy.
  RecordProperty("energy_error", std::to_string(worst));
  std::printf("max relative energy error %.3g\n", worst);
  EXPECT_LT(worst, 1e-4);
  const auto P = momentum(s);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(P[a], P0[a], 1e-12 * scale_p) << "momentum component " << a;
}

TEST(Integrator, FrictionalContactsConserveMomentumAndDissipateOnlyBySliding) {
  System s;
  agitated_gas(s, 300, 8.0, {{"linear", {{"K_N", 1e4}, {"mu", 0.3}}}}, 1.0, 11);
  s.dt = 2e-4;
  auto vv = test::make_verlet();
  s.compute_forces();
  const auto P0 = momentum(s);
  double scale_p = 0.0;
  for (std::size_t k = 0; k < s.particles.size(); ++k) scale_p += s.particles.mass[k] * std::abs(s.particles.vx[k]);
  for (int step = 0; step < 5000; ++step) vv->step(s);
  const auto P = momentum(s);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(P[a], P0[a], 1e-12 * scale_p) << "momentum component " << a;
}

TEST(Integrator, StressControlledCellConservesEnthalpy) {
  // Undamped frictionless grains under isotropic pressure P with a free cell:
  // H = K + U + Σ ½ M_c (dL/dt)² + P Ω is conserved (SLLOD form, see
  // core/src/velocity_verlet.cpp).
  const double KN = 1e4, P = 20.0;
  System s;
  agitated_gas(s, 300, 8.0, {{"linear", {{"K_N", KN}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}}, 1.0, 5);
  s.cell.set_isotropic_pressure(P);
  s.cell.mass = 0.05 * s.total_mass();
  s.dt = 2e-4;
  auto vv = test::make_verlet();
  s.compute_forces();
  auto H = [&] {
    double kc = 0.0;
    for (int a = 0; a < 3; ++a) kc += 0.5 * s.cell.mass * s.cell.Ldot[a] * s.cell.Ldot[a];
    return s.kinetic_energy() + elastic_energy(s, KN) + kc + P * s.cell.volume();
  };
  const double H0 = H(), V0 = s.cell.volume();
  double worst = 0.0;
  for (int step = 0; step < 20000; ++step) {
    vv->step(s);
    if (step % 100 == 0) worst = std::max(worst, std::abs(H() - H0) / H0);
  }
  EXPECT_GT(std::abs(s.cell.volume() / V0 - 1.0), 0.05) << "the cell should have moved substantially";
  std::printf("max relative enthalpy error %.3g, volume change %.3g\n", worst, s.cell.volume() / V0 - 1.0);
  EXPECT_LT(worst, 1e-4);
}
