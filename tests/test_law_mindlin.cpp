// Tangential laws through the real kernel: the Mindlin spring K_T = (2 − 2ν)/(2 − ν) K_N,
// the Coulomb threshold μ F_N^E (also with a meniscus adding attraction), and energy
// over closed load–unload cycles with the K_T rescaling (no energy created).
// Grains are driven kinematically (1/m = 1/I = 0) through velocity Verlet; the
// tangential motion comes from spinning both grains, so h stays exact.
#include <gtest/gtest.h>

#include <cmath>

#include "test_law_helpers.hpp"
#include "wetdem/random.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;

constexpr double kR = 0x1p-14;  // 61 µm
constexpr double kL = 0x1p-9;
constexpr double kE = 7e10, kNu = 0.3, kMu = 0.3;
const double kRatio = (2 - 2 * kNu) / (2 - kNu);  // K_T/K_N

// Grain 1 on top of grain 0 (n = +z) with deflection h, both kinematic and at rest.
void stack(System& s, const Composition& laws, double h, double R1 = kR) {
  const Vec x0{0.5 * kL, 0.5 * kL, 0.25 * kL};
  const Vec x1 = x0 + Vec{0, 0, kR + R1 - h};
  test::setup(s, {kL, kL, kL}, {{x0, kR}, {x1, R1}}, laws, 2500.0, 0.2 * kR);
  make_kinematic(s, 0);
  make_kinematic(s, 1);
  s.dt = s.time_step.dt = 1e-9;
  s.compute_forces();  // first evaluation at rest: no increment
}

// Spins giving the contact points of 1 a velocity `delta/dt · d` relative to 0
// (d a unit vector in the tangent plane), with no rolling and no twist.
Vec sliding_spin(const System& s, const Vec& d, double delta) {
  const PairResult r = pair_result(s);
  const double l = s.particles.radius[0] + s.particles.radius[1] - r.h;  // l0 + l1
  return (-delta / (s.dt * l)) * cross(r.n, d);
}

Composition hertz_mindlin(double mu = kMu) {
  return {{"hertz", {{"E", kE}, {"nu", kNu}}}, {"mindlin", {{"nu", kNu}, {"mu", mu}}}};
}

// Drives tangentially at constant speed; checks the elastic branch F_T = K_T u
// and the start of sliding at exactly μ F_N^E.
void coulomb_threshold(const Composition& laws, double h, double kt, double fe, double fn_total, double mu) {
  System s;
  stack(s, laws, h);
  auto integ = test::make_verlet();
  const double u_slide = mu * fe / kt;
  const double du = u_slide / 200.3;
  const Vec w = sliding_spin(s, {1, 0, 0}, du);
  set_velocity(s, 0, {0, 0, 0}, w);
  set_velocity(s, 1, {0, 0, 0}, w);
  double fmax = 0;
  long first_sliding = -1;
  for (long k = 1; k <= 400; ++k) {
    integ->step(s);
    const PairResult r = pair_result(s);
    ASSERT_EQ(r.h, h);
    EXPECT_LE(rel(r.fn, fn_total), 1e-12);
    const double ft = norm(r.ft);
    fmax = std::max(fmax, ft);
    // the contact point of 1 moves along +x relative to 0: the force on 1 is along -x
    EXPECT_LE(std::abs(r.ft[1]) + std::abs(r.ft[2]), 1e-12 * ft);
    EXPECT_LT(r.ft[0], 0.0);
    const bool sliding = (r.state & kSliding) != 0;
    if (kt * du * static_cast<double>(k) < mu * fe) {
      EXPECT_FALSE(sliding) << "step " << k;
      EXPECT_LE(rel(ft, kt * du * static_cast<double>(k)), 1e-9) << "step " << k;
    } else {
      if (first_sliding < 0) first_sliding = k;
      EXPECT_TRUE(sliding) << "step " << k;
      EXPECT_LE(rel(ft, mu * fe), 1e-12) << "step " << k;
      EXPECT_EQ(s.counts().sliding, 1u);
    }
  }
  EXPECT_EQ(first_sliding, 201);
  EXPECT_LE(rel(fmax, mu * fe), 1e-12);
}

TEST(LawMindlin, StiffnessAndCoulombThreshold) {
  for (double h : {0x1p-26, 0x1p-22}) {
    const double Rs = 0.5 * kR;
    const double fe = hertz_fn(kE, kNu, Rs, h), kt = kRatio * hertz_kn(kE, kNu, Rs, h);
    coulomb_threshold(hertz_mindlin(), h, kt, fe, fe, kMu);
    coulomb_threshold(hertz_mindlin(0.7), h, kt, fe, fe, 0.7);
  }
}

TEST(LawMindlin, CoulombUsesElasticForceOnlyWithMeniscus) {
  // Maugis meniscus: fn = F_N^E − F0, but the threshold stays μ F_N^E.  At
  // h = 2^-30 the net normal force is attractive (F_N^E ≈ 0.29 F0).
  const double a = 2 * kR, gamma = 0.0727;
  const double F0 = M_PI * a * gamma;
  for (double h : {0x1p-30, 0x1p-26, 0x1p-22}) {
    Composition laws = hertz_mindlin();
    laws.push_back({"capillary_maugis", {{"V_m", 1e-3 * a * a * a}, {"gamma", gamma}}});
    const double Rs = 0.5 * kR;
    const double fe = hertz_fn(kE, kNu, Rs, h), kt = kRatio * hertz_kn(kE, kNu, Rs, h);
    std::printf("[mindlin] h = %.3g m: F_N^E/F0 = %.3g, net fn/F0 = %.3g\n", h, fe / F0, (fe - F0) / F0);
    coulomb_threshold(laws, h, kt, fe, fe - F0, kMu);
  }
}

TEST(LawMindlin, LinearLawCoulombThreshold) {
  const double KN = 4e9 * 2 * kR, h = 0x1p-26;
  coulomb_threshold({{"linear", {{"K_N", KN}, {"K_T_over_K_N", 0.5}, {"mu", 0.4}}}}, h, 0.5 * KN, KN * h, KN * h, 0.4);
}

// A closing pair within reach (here of a meniscus) will touch at K_N: the
// time step sees K_N before the contact forms (contact_batch.hpp, k_step);
// an opening pair apart does not count.
TEST(LawLinear, ClosingPairWithinReachSetsTheTimeStep) {
  const double KN = 4e9 * 2 * kR, Vm = 1e-3 * 8 * kR * kR * kR;
  System s;
  const Vec x0{0.25 * kL, 0.5 * kL, 0.5 * kL};
  test::setup(s, {kL, kL, kL}, {{x0, kR}, {x0 + Vec{2 * kR + 0x1p-24, 0, 0}, kR, {-0.01, 0, 0}}},
              {{"linear", {{"K_N", KN}, {"mu", 0.3}}}, {"capillary_maugis", {{"V_m", Vm}, {"gamma", 0.0727}}}},
              2500.0, 0.2 * kR);
  s.dt = 1e-9;
  const double mstar = s.particles.mass[0] / 2;
  s.compute_forces();
  ASSERT_TRUE(pair_result(s).in_range);
  EXPECT_EQ(pair_result(s).fn, 0.0);  // apart, and no bridge before a first contact
  EXPECT_LE(rel(s.max_stiffness_over_mass() * mstar, KN), 1e-15);
  set_velocity(s, 1, {0.01, 0, 0});
  s.compute_forces();
  EXPECT_EQ(s.max_stiffness_over_mass(), 0.0);
}

// Kinematic driver that integrates the work done on the grains by the
// tangential force (and its torques) from the kernel's stored results:
// over one step, ½ (F_k + F_k+1) · (displacement of the step).
struct WorkMeter {
  System& s;
  Integrator& integ;
  PairResult prev;
  double W = 0, Wabs = 0;
  Vec U{0, 0, 0};  // net tangential displacement of the contact points of 1 relative to 0
  WorkMeter(System& sys, Integrator& in) : s(sys), integ(in), prev(pair_result(sys)) {}

  void run(const Vec& v1, const Vec& w, long n) {
    set_velocity(s, 0, {0, 0, 0}, w);
    set_velocity(s, 1, v1, w);
    for (long k = 0; k < n; ++k) {
      const PairResult r0 = pair_result(s);
      const double l = s.particles.radius[0] + s.particles.radius[1] - r0.h;
      U = U + (-s.dt * l) * cross(w, r0.n);
      integ.step(s);
      const PairResult cur = pair_result(s);
      const double dW = 0.5 * s.dt * (dot(prev.ft + cur.ft, v1) + dot(prev.t0 + cur.t0, w) + dot(prev.t1 + cur.t1, w));
      W += dW;
      Wabs += std::abs(dW);
      prev = cur;
    }
  }
  // Tangential move by displacement `u` (in the tangent plane) in n steps.
  void slide(const Vec& u, long n) {
    const double d = norm(u);
    if (d == 0) return;
    run({0, 0, 0}, sliding_spin(s, (1.0 / d) * u, d / static_cast<double>(n)), n);
  }
  // Normal move to deflection h_to in n steps.
  void press_to(double h_to, long n) {
    const double dh = h_to - pair_result(s).h;
    run({0, 0, -dh / (s.dt * static_cast<double>(n))}, {0, 0, 0}, n);
  }
};

TEST(LawMindlin, RescalingCreatesNoEnergyInAClosedCycle) {
  // load normally (K1), slide by u, unload normally (K_T rescaled to K2), slide back by u:
  // W = ½ u² (K2 − K1) < 0.  (Without the rescaling W would be ½ u² (K1 − K2) > 0.)
  const double h1 = 0x1p-22, h2 = 0x1p-25;
  System s;
  stack(s, hertz_mindlin(), 0x1p-27);
  auto integ = test::make_verlet();
  WorkMeter m(s, *integ);
  m.press_to(h1, 500);
  const double K1 = kRatio * hertz_kn(kE, kNu, 0.5 * kR, pair_result(s).h);
  const double u = 0.5 * kMu * hertz_fn(kE, kNu, 0.5 * kR, h2) / (kRatio * hertz_kn(kE, kNu, 0.5 * kR, h2));
  m.slide({u, 0, 0}, 300);
  EXPECT_LE(rel(norm(pair_result(s).ft), K1 * u), 1e-9);
  m.press_to(h2, 500);
  const double K2 = kRatio * hertz_kn(kE, kNu, 0.5 * kR, pair_result(s).h);
  EXPECT_LE(rel(norm(pair_result(s).ft), K2 * u), 1e-9);  // rescaled by K2/K1
  m.slide({-u, 0, 0}, 300);
  EXPECT_LE(norm(pair_result(s).ft), 1e-9 * K2 * u);  // back to zero force
  m.press_to(0x1p-27, 500);
  const double W_expected = 0.5 * u * u * (K2 - K1);
  std::printf("[mindlin] closed cycle: W = %.6e J, expected %.6e J (rel. error %.1e)\n", m.W, W_expected,
              rel(m.W, W_expected));
  EXPECT_LE(rel(m.W, W_expected), 1e-8);
  EXPECT_LT(m.W, 0.0);
}

// Random closed cycles (normal loading/unloading, tangential moves in any
// direction, with sliding) that end where they started: W <= 0 to rounding.
void random_cycles(const Composition& laws, double& worst) {
  Rng rng(20150789);
  auto uni = [&] { return rng.uniform(); };
  for (int trial = 0; trial < 20; ++trial) {
    const double h0 = 0x1p-24;
    System s;
    stack(s, laws, h0);
    auto integ = test::make_verlet();
    WorkMeter m(s, *integ);
    // half the trials mostly elastic, half with much sliding (sliding distance ≈ 0.24 h)
    const double u_scale = (trial % 2 ? 0.5 : 0.05) * h0;
    for (int phase = 0; phase < 30; ++phase) {
      if (phase % 2 == 0) {
        m.press_to(h0 * std::pow(2.0, 4.0 * uni() - 2.5), 50 + static_cast<long>(200 * uni()));
      } else {
        const double t = 2 * M_PI * uni();
        m.slide({u_scale * uni() * std::cos(t), u_scale * uni() * std::sin(t), 0}, 50 + static_cast<long>(200 * uni()));
      }
    }
    m.slide({-m.U[0], -m.U[1], 0}, 300);  // close the cycle: back to the start ...
    m.press_to(h0, 300);
    EXPECT_LE(norm(m.U), 1e-12 * u_scale);
    EXPECT_LE(std::abs(pair_result(s).h - h0), 1e-8 * h0);  // positions round off
    EXPECT_LE(m.W, 1e-12 * m.Wabs) << "trial " << trial;    // ... having created no energy
    worst = std::max(worst, m.W / m.Wabs);
  }
}

TEST(LawMindlin, RandomClosedCyclesCreateNoEnergy) {
  double worst = -1;
  random_cycles(hertz_mindlin(), worst);
  std::printf("[mindlin] random closed cycles: max W / sum|dW| = %.3e (must be <= 0)\n", worst);
  worst = -1;
  random_cycles({{"linear", {{"K_N", 4e9 * 2 * kR}}}}, worst);
  std::printf("[linear] random closed cycles: max W / sum|dW| = %.3e (must be <= 0)\n", worst);
}

TEST(LawMindlin, HistoryReleasedWhenTheContactOpens) {
  // with a meniscus, so that the open pair stays within reach and mindlin itself sees h < 0
  Composition laws = hertz_mindlin();
  laws.push_back({"capillary_maugis", {{"V_m", 1e-3 * 8 * kR * kR * kR}}});
  System s;
  stack(s, laws, 0x1p-24);
  auto integ = test::make_verlet();
  WorkMeter m(s, *integ);
  m.slide({0.01 * 0x1p-24, 0, 0}, 100);
  EXPECT_GT(norm(pair_result(s).ft), 0.0);
  m.press_to(-0x1p-24, 100);  // open
  ASSERT_TRUE(pair_result(s).in_range);
  EXPECT_LT(pair_result(s).fn, 0.0);  // held by the meniscus
  const long p = find_pair(s, 0, 1);
  for (const char* c : {"mindlin.ft_x", "mindlin.ft_y", "mindlin.ft_z", "mindlin.kt"})
    EXPECT_EQ(s.contacts.history[s.contacts.column(c)][p], 0.0) << c;
  m.press_to(0x1p-24, 100);  // closes again with no memory
  EXPECT_EQ(norm(pair_result(s).ft), 0.0);
}

}  // namespace
