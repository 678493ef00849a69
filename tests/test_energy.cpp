// The energy budget (wetdem/energy.hpp, docs/energy.md): it closes, each
// mechanism's dissipation is the one physics gives, and keeping it changes
// no trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_support.hpp"
#include "wetdem/energy.hpp"
#include "wetdem/random.hpp"

using namespace wetdem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Two grains of radius 0.5 (density 1) on the x axis, gap `gap`, closing at
/// relative speed `v` (v < 0: separating).
void pair(System& s, const std::vector<std::pair<std::string, json>>& laws, double gap, double v) {
  std::vector<test::Grain> g(2);
  g[0] = {{4.0, 5.0, 5.0}, 0.5, {0.5 * v, 0, 0}, {0, 0, 0}};
  g[1] = {{5.0 + gap, 5.0, 5.0}, 0.5, {-0.5 * v, 0, 0}, {0, 0, 0}};
  test::setup(s, {10.0, 10.0, 10.0}, g, laws, 1.0, 0.2);
  s.set_energy_budget(true);
}

/// A few grains with random velocities and spins in a small periodic box:
/// they collide, slide, roll, and form and break menisci.
void few_grains(System& s, std::uint64_t seed) {
  const double L = 3.2;
  auto g = test::random_grains(8, L, 0.45, 0.55, seed, /*allow_overlap=*/false);
  Rng rng(seed + 1);
  for (auto& q : g) {
    q.v = {0.6 * rng.normal(), 0.6 * rng.normal(), 0.6 * rng.normal()};
    q.w = {0.5 * rng.normal(), 0.5 * rng.normal(), 0.5 * rng.normal()};
  }
  test::setup(s, {L, L, L}, g,
              {{"hertz", {{"E", 1e5}, {"nu", 0.3}}},
               {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
               {"viscous", {{"zeta", 0.2}}},
               {"rolling_pivoting", {{"K_R", 20.0}, {"mu_R", 0.05}}},
               {"capillary_maugis", {{"V_m", 2e-3}, {"gamma", 0.1}}}},
              1.0, 0.2);
  s.set_energy_budget(true);
}

/// Velocity Verlet's kinetic energy at whole steps exceeds the work of the
/// forces by (dt²/8) Σ (|F|²/m + |T|²/I), taken at the two ends
/// (docs/energy.md): this, at the current state.
double verlet_term(const System& s) {
  const Particles& p = s.particles;
  double t = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k)
    t += (p.fx[k] * p.fx[k] + p.fy[k] * p.fy[k] + p.fz[k] * p.fz[k]) * p.inv_mass[k] +
         (p.tx[k] * p.tx[k] + p.ty[k] * p.ty[k] + p.tz[k] * p.tz[k]) * p.inv_inertia[k];
  return s.dt * s.dt / 8.0 * t;
}

struct Closure {
  double worst = 0.0;  // max over the run of |residual| / scale
  double verlet = 0.0;  // worst |residual − (verlet_term at the start − at the end)| / scale
  EnergyBudget end;
};

Closure run(System& s, double dt, double duration, const std::string& integrator = "velocity_verlet") {
  s.dt = dt;
  auto vv = test::make_integrator(integrator);
  s.compute_forces();
  s.reset_energy_budget();
  const double t0 = verlet_term(s);
  Closure c;
  const long n = std::lround(duration / dt);
  for (long k = 0; k < n; ++k) {
    vv->step(s);
    const double r = s.energy().residual(), scale = s.energy().scale();
    c.worst = std::max(c.worst, std::fabs(r) / scale);
    c.verlet = std::max(c.verlet, std::fabs(r - (t0 - verlet_term(s))) / scale);
  }
  c.end = s.energy();
  return c;
}

}  // namespace

TEST(Energy, DampedLinearCollisionDissipatesOneMinusESquared) {
  // K_N = 1e4, m* = π/12: a contact lasts T = π sqrt(m*/K_N) / sqrt(1 − ζ²); dt = T/400.
  const double KN = 1e4, zeta = 0.3, v = 0.5, mstar = kPi / 12.0;
  System s;
  pair(s, {{"linear", {{"K_N", KN}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}, {"viscous", {{"zeta", zeta}}}}, 0.01, v);
  const double T = kPi * std::sqrt(mstar / KN) / std::sqrt(1.0 - zeta * zeta);
  const Closure c = run(s, T / 400, 0.01 / v + 2 * T);
  const double e = std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
  const double K0 = 0.5 * mstar * v * v;
  EXPECT_EQ(s.counts().touching, 0u) << "the grains should have parted";
  // (the dashpot's force jumps at first touch and at the end: e to O(dt))
  EXPECT_NEAR(c.end.D[kDissipationDamping] / K0, 1.0 - e * e, 2e-3 * (1.0 - e * e));
  EXPECT_NEAR(c.end.K_translation / K0, e * e, 1e-2 * e * e);
  // the linear spring's work is its energy but at first touch and at parting,
  // where its force has a kink (O(dt²)); the grains are free at both ends,
  // so the budget closes to rounding
  EXPECT_LT(std::fabs(c.end.D[kDissipationNumerical]), 1e-4 * K0);
  EXPECT_EQ(c.end.D[kDissipationFriction], 0.0);
  EXPECT_NEAR(c.end.K_translation + c.end.D[kDissipationDamping] + c.end.D[kDissipationNumerical], K0, 1e-12 * K0);
  EXPECT_LT(std::fabs(c.end.residual()), 1e-12 * K0);
  // in between, by Verlet's (dt²/8) Σ |F|²/m: (π/400)²/8 ≈ 8e-6
  EXPECT_LT(c.worst, 2e-5);
}

TEST(Energy, ElasticCollisionStoresItsKineticEnergyAtThePeak) {
  // Undamped linear spring: at the deepest deflection the kinetic energy of
  // the approach is all in U_normal = ½ K_N h_max², h_max = v sqrt(m*/K_N).
  const double KN = 1e4, v = 0.5, mstar = kPi / 12.0;
  System s;
  pair(s, {{"linear", {{"K_N", KN}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}}, 0.01, v);
  const double T = kPi * std::sqrt(mstar / KN), dt = T / 400;
  s.dt = dt;
  auto vv = test::make_verlet();
  s.compute_forces();
  s.reset_energy_budget();
  const double K0 = 0.5 * mstar * v * v;
  double peak = 0.0;
  for (long k = 0; k < std::lround((0.01 / v + 1.5 * T) / dt); ++k) {
    vv->step(s);
    peak = std::max(peak, s.energy().U[kEnergyNormal]);
  }
  EXPECT_NEAR(peak / K0, 1.0, 1e-4);  // the sampled peak: within (π/400)²/2 of it
  EXPECT_EQ(s.counts().touching, 0u);
  EXPECT_NEAR(s.energy().K_translation / K0, 1.0, 1e-6);
  EXPECT_LT(std::fabs(s.energy().residual()), 1e-12 * K0);
}

TEST(Energy, PressureWorksOnTheCell) {
  // Grains at rest far apart, the cell under isotropic P with a viscosity:
  // W_ext = P (Ω0 − Ω) and it goes into K_cell and D_cell (docs/energy.md).
  System s;
  std::vector<test::Grain> g = {{{2.0, 2.0, 2.0}, 0.5}, {{7.0, 7.0, 7.0}, 0.5}};
  test::setup(s, {10.0, 10.0, 10.0}, g, {{"linear", {{"K_N", 1e4}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}}, 1.0, 0.2);
  s.set_energy_budget(true);
  const double P = 0.01;
  s.cell.set_isotropic_pressure(P);
  s.cell.mass = 10.0;
  s.cell.viscosity = 5.0;
  const double V0 = s.cell.volume();
  const Closure c = run(s, 1e-3, 2.0);
  const EnergyBudget& e = c.end;
  const double W = P * (V0 - s.cell.volume());
  std::printf("P dOmega %.6g W_ext %.6g K_cell %.4g D_cell %.4g residual/scale: max %.2g, at the end %.2g\n", W,
              e.W_external, e.K_cell, e.D[kDissipationCell], c.worst, std::fabs(e.residual()) / e.scale());
  ASSERT_GT(W, 0.1) << "the cell should have shrunk";
  EXPECT_NEAR(e.W_external / W, 1.0, 1e-6);
  EXPECT_GT(e.D[kDissipationCell], 0.1 * W);
  EXPECT_NEAR((e.K_cell + e.D[kDissipationCell]) / W, 1.0, 1e-4);
  EXPECT_EQ(e.K_translation, 0.0);
  // the first steps, where the scale is still small, are off by η dt/M relatively
  EXPECT_LT(c.worst, 2 * 5.0 * 1e-3 / 10.0);
  EXPECT_LT(std::fabs(e.residual()), 1e-6 * e.scale());
}

TEST(Energy, BrokenMeniscusLosesItsPotential) {
  // Touching grains with a meniscus, separating at v: the meniscus stretches
  // to D_r and breaks, and the kinetic energy lost is
  // ∫_0^{D_r} F_cap dD = F0 (D_r + sqrt(c) − sqrt(D_r² + c)), F0 = π a γ,
  // a = 4R* = 1, c = 4 V_m/(π a).
  const double gamma = 0.1, Vm = 1e-3, Dr = std::cbrt(Vm), a = 1.0;
  const double F0 = kPi * a * gamma, cc = 4.0 * Vm / (kPi * a);
  const double W = F0 * (Dr + std::sqrt(cc) - std::sqrt(Dr * Dr + cc));
  const double mstar = kPi / 12.0, v = std::sqrt(2.0 * 3.0 * W / mstar);  // K0 = 3 W
  System s;
  pair(s, {{"linear", {{"K_N", 1e4}, {"K_T_over_K_N", 0.0}, {"mu", 0.0}}}, {"capillary_maugis", {{"V_m", Vm}, {"gamma", gamma}}}},
       -1e-6, -v);
  const Closure c = run(s, 2e-5 * Dr / v, 1.5 * Dr / v);
  EXPECT_EQ(s.counts().distant + s.counts().touching, 0u) << "the meniscus should have broken";
  EXPECT_NEAR(c.end.D[kDissipationCapillary] / W, 1.0, 1e-4);
  const double K0 = 0.5 * mstar * v * v;
  EXPECT_NEAR((K0 - c.end.K_translation) / W, 1.0, 1e-4);
  EXPECT_LT(c.worst, 1e-9);
}

TEST(Energy, BudgetClosesOverADynamicRunAtSecondOrderInDt) {
  // Hertz + Mindlin + damping + rolling resistance + menisci, 8 grains.
  // K_N at the collisions' peaks is ~2e3 (m ≈ 0.5): sqrt(m*/K_N) ≈ 0.01.
  const double dt = 4e-5, duration = 2.0;
  System a, b;
  few_grains(a, 3);
  few_grains(b, 3);
  const Closure c1 = run(a, dt, duration);
  const Closure c2 = run(b, dt / 2, duration);
  const EnergyBudget& e = c1.end;
  std::printf("residual (max over the run / scale): dt %.3g, dt/2 %.3g, order %.2f\n", c1.worst, c2.worst,
              std::log2(c1.worst / c2.worst));
  std::printf("touching %zu distant %zu\n", a.counts().touching, a.counts().distant);
  std::printf("W_ext %.4g K %.4g U %.4g D: damping %.4g friction %.4g rolling %.4g capillary %.4g numerical %.3g\n",
              e.W_external, e.kinetic(), e.stored(), e.D[0], e.D[1], e.D[2], e.D[3], e.D[4]);
  // every mechanism was at work
  for (unsigned t : {kDissipationDamping, kDissipationFriction, kDissipationRolling, kDissipationCapillary})
    EXPECT_GT(e.D[t], 1e-3 * e.scale()) << "dissipation term " << t;
  EXPECT_EQ(e.W_external, 0.0);  // fixed cell
  EXPECT_LT(c1.worst, 1e-6);
  EXPECT_LT(c2.worst, c1.worst / 3.0) << "second order: halving dt divides the residual by about 4";
  // and that residual is Verlet's own, to rounding: nothing leaks from the accounting
  std::printf("residual beyond Verlet's end terms / scale: dt %.2g, dt/2 %.2g\n", c1.verlet, c2.verlet);
  EXPECT_LT(c1.verlet, 1e-11);
  EXPECT_LT(c2.verlet, 1e-11);
  EXPECT_LT(std::fabs(c2.end.D[kDissipationNumerical]), std::fabs(e.D[kDissipationNumerical]) / 3.0);
}

TEST(Energy, KeepingTheBudgetChangesNoTrajectory) {
  System a, b;
  few_grains(a, 5);
  few_grains(b, 5);
  b.set_energy_budget(false);
  run(a, 4e-5, 0.5);
  run(b, 4e-5, 0.5);
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    EXPECT_EQ(a.particles.sx[k], b.particles.sx[k]);
    EXPECT_EQ(a.particles.vy[k], b.particles.vy[k]);
    EXPECT_EQ(a.particles.wz[k], b.particles.wz[k]);
  }
}

TEST(Energy, BudgetIsTheSameBitsForOneAndTwoThreads) {
  // 400 grains, many chunks of the store: the chunks' sums are combined in chunk order.
  auto make = [](System& s, int threads) {
    auto g = test::random_grains(400, 9.0, 0.45, 0.55, 11, /*allow_overlap=*/false);
    Rng rng(12);
    for (auto& q : g) q.v = {0.3 * rng.normal(), 0.3 * rng.normal(), 0.3 * rng.normal()};
    test::setup(s, {9.0, 9.0, 9.0}, g,
                {{"hertz", {{"E", 1e5}, {"nu", 0.3}}},
                 {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
                 {"viscous", {{"zeta", 0.2}}},
                 {"capillary_maugis", {{"V_m", 2e-3}, {"gamma", 0.1}}}},
                1.0, 0.2);
    s.set_energy_budget(true);
    s.threads = threads;
  };
  System a, b;
  make(a, 1);
  make(b, 2);
  run(a, 2e-4, 0.04);
  run(b, 2e-4, 0.04);
  std::printf("pairs %zu, touching %zu, distant %zu\n", a.contacts.size(), a.counts().touching, a.counts().distant);
  ASSERT_GT(a.contacts.size(), 2 * 128u) << "several chunks";
  const std::vector<double> x = a.energy().values(), y = b.energy().values();
  for (std::size_t k = 0; k < x.size(); ++k)
    EXPECT_EQ(x[k], y[k]) << EnergyBudget::column_names()[k];
  EXPECT_GT(a.energy().D[kDissipationDamping], 0.0);
}

TEST(Energy, GearKeepsTheBudgetToItsOwnAccuracy) {
  // Gear evaluates the forces with the velocities predicted at t + dt, not
  // at mid-step: the laws' work is measured to first order in dt per step.
  const double dt = 4e-5, duration = 2.0;
  System a, b;
  few_grains(a, 3);
  few_grains(b, 3);
  const Closure c1 = run(a, dt, duration, "gear");
  const Closure c2 = run(b, dt / 2, duration, "gear");
  std::printf("gear: residual (max over the run / scale): dt %.3g, dt/2 %.3g, order %.2f\n", c1.worst, c2.worst,
              std::log2(c1.worst / c2.worst));
  EXPECT_LT(c1.worst, 2e-3);
  EXPECT_GT(c1.worst / c2.worst, 1.6) << "first order";
  EXPECT_LT(c1.worst / c2.worst, 2.5) << "first order";
}
