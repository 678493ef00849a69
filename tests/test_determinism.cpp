// Determinism: bitwise identical results for 1 and 2 threads and from run to
// run; a run killed (SIGKILL) or stopped (SIGTERM) and resumed writes exactly
// the same time series as one that was not interrupted.
#include <gtest/gtest.h>

#include <algorithm>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "cli.hpp"
#include "test_support.hpp"
#include "wetdem/random.hpp"
#include "wetdem/step_hooks.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {

void agitated_dense_system(System& s, int threads) {
  auto g = test::random_grains(1200, 13.0, 0.4, 0.6, 21, false);
  Rng rng(5);
  for (auto& q : g) q.v = {rng.normal(), rng.normal(), rng.normal()};
  test::setup(s, {13, 13, 13}, g, {{"linear", {{"K_N", 2e3}, {"mu", 0.4}}}, {"viscous", {{"zeta", 0.2}}}}, 1.0, 0.2);
  s.max_overlap_fraction = 1.0;
  s.threads = threads;
  s.sort_interval = 2;  // exercise the spatial renumbering too
  s.dt = 5e-4;
  s.cell.set_isotropic_pressure(1.0);  // the cell moves too
  s.cell.mass = 10.0;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_identical(const System& a, const System& b) {
  const Particles &p = a.particles, &q = b.particles;
  EXPECT_TRUE(same_bits(p.sx, q.sx) && same_bits(p.sy, q.sy) && same_bits(p.sz, q.sz)) << "positions differ";
  EXPECT_TRUE(same_bits(p.vx, q.vx) && same_bits(p.vy, q.vy) && same_bits(p.vz, q.vz)) << "velocities differ";
  EXPECT_TRUE(same_bits(p.wx, q.wx) && same_bits(p.fx, q.fx) && same_bits(p.tz, q.tz)) << "spins/forces differ";
  EXPECT_EQ(std::memcmp(a.cell.L.data(), b.cell.L.data(), sizeof(double) * 3), 0) << "cell differs";
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t c = 0; c < a.contacts.n_columns(); ++c)
    EXPECT_TRUE(same_bits(a.contacts.history[c], b.contacts.history[c])) << "history column " << c;
}

void run(System& s, int steps) {
  auto vv = test::make_verlet();
  for (int k = 0; k < steps; ++k) vv->step(s);
}

}  // namespace

TEST(Determinism, OneAndTwoThreadsGiveTheSameBits) {
  System a, b, c;
  agitated_dense_system(a, 1);
  agitated_dense_system(b, 2);
  agitated_dense_system(c, 2);
  c.vector_path = false;  // the portable phases read the grains' arrays, not packed copies
  run(a, 400);
  run(b, 400);
  run(c, 400);
  ASSERT_GT(a.neighbours.rebuilds(), 2);
  ASSERT_GT(a.counts().sliding, 0u);
  expect_identical(a, b);
  {
    SCOPED_TRACE("two threads, portable path");
    expect_identical(a, c);
  }
}

// The built-in integrator's step, whose hooks make the first half kick and
// the drift in the force evaluation's first pass over the grains (with the
// neighbour list's check) and the second half kick in its gather
// (System::compute_forces(StepHooks&)), gives the bits of the same step made
// of its parts one after the other, with the list's check on the drifted
// grains: also on the steps that rebuild the list.
TEST(Determinism, KickDriftInTheForcePassGivesTheSameBitsAsTheStepApart) {
  auto apart = [](System& s) {  // velocity Verlet written out, kick-drift first
    if (!s.forces_valid) s.compute_forces();
    const double half = 0.5 * s.dt;
    kick_cell(s, half);
    Cell& c = s.cell;
    Particles& P = s.particles;
    double e[3] = {c.rate(0), c.rate(1), c.rate(2)};
    double ds[3];
    for (int a = 0; a < 3; ++a) ds[a] = s.dt / (c.L[a] + 0.5 * s.dt * c.Ldot[a]);  // stress-controlled axes
    for (std::size_t k = 0; k < P.size(); ++k) {
      P.vx[k] += half * (P.fx[k] * P.inv_mass[k] - e[0] * P.vx[k]);
      P.vy[k] += half * (P.fy[k] * P.inv_mass[k] - e[1] * P.vy[k]);
      P.vz[k] += half * (P.fz[k] * P.inv_mass[k] - e[2] * P.vz[k]);
      P.wx[k] += half * P.tx[k] * P.inv_inertia[k];
      P.wy[k] += half * P.ty[k] * P.inv_inertia[k];
      P.wz[k] += half * P.tz[k] * P.inv_inertia[k];
      P.sx[k] += ds[0] * P.vx[k];
      P.sy[k] += ds[1] * P.vy[k];
      P.sz[k] += ds[2] * P.vz[k];
    }
    drift_cell(s, s.dt);
    s.compute_forces();
    for (int a = 0; a < 3; ++a) e[a] = c.rate(a);
    for (std::size_t k = 0; k < P.size(); ++k) {
      P.vx[k] += half * (P.fx[k] * P.inv_mass[k] - e[0] * P.vx[k]);
      P.vy[k] += half * (P.fy[k] * P.inv_mass[k] - e[1] * P.vy[k]);
      P.vz[k] += half * (P.fz[k] * P.inv_mass[k] - e[2] * P.vz[k]);
      P.wx[k] += half * P.tx[k] * P.inv_inertia[k];
      P.wy[k] += half * P.ty[k] * P.inv_inertia[k];
      P.wz[k] += half * P.tz[k] * P.inv_inertia[k];
    }
    kick_cell(s, half);
    s.time += s.dt;
    ++s.step;
  };
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    System a, b;
    agitated_dense_system(a, threads);
    agitated_dense_system(b, threads);
    run(a, 300);
    for (int k = 0; k < 300; ++k) apart(b);
    ASSERT_GT(a.neighbours.rebuilds(), 4);  // several in the team's pass (the first is before it)
    EXPECT_EQ(a.neighbours.rebuilds(), b.neighbours.rebuilds());
    expect_identical(a, b);
  }
}

// The hooks' contract (wetdem/step_hooks.hpp): in each evaluation every grain
// goes once through before_forces and once through after_forces, whatever the
// thread count, also on the evaluations that rebuild the list and renumber the
// grains (renumbered() comes before after_forces, with the new order).
TEST(Determinism, StepHooksSeeEveryGrainOncePerEvaluation) {
  struct Counting final : StepHooks {  // symplectic Euler in a fixed cell, counting the calls per grain
    explicit Counting(const System& s) : StepHooks(true, true), dt(s.dt) {
      for (int a = 0; a < 3; ++a) ds[a] = s.dt / s.cell.L[a];
      before.assign(s.particles.size(), 0);
      after.assign(s.particles.size(), 0);
    }
    void before_forces(Particles& P, std::size_t b, std::size_t e) const override {
      for (std::size_t k = b; k < e; ++k) {
        P.vx[k] += dt * P.fx[k] * P.inv_mass[k];
        P.vy[k] += dt * P.fy[k] * P.inv_mass[k];
        P.vz[k] += dt * P.fz[k] * P.inv_mass[k];
        P.sx[k] += ds[0] * P.vx[k];
        P.sy[k] += ds[1] * P.vy[k];
        P.sz[k] += ds[2] * P.vz[k];
        ++before[k];
      }
    }
    void after_forces(Particles&, std::size_t b, std::size_t e) const override {
      for (std::size_t k = b; k < e; ++k) ++after[k];
    }
    void after_forces_list(Particles&, const std::uint32_t* g, std::size_t n) const override {
      for (std::size_t q = 0; q < n; ++q) ++after[g[q]];
    }
    void renumbered(const std::vector<std::uint32_t>& order) override {
      std::vector<int> b(before.size());
      for (std::size_t k = 0; k < order.size(); ++k) b[k] = before[order[k]];
      before = b;
      ++sorts;
    }
    double dt, ds[3];
    mutable std::vector<int> before, after;
    int sorts = 0;
  };
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    System s;
    agitated_dense_system(s, threads);
    s.sort_interval = 1;
    s.compute_forces();
    int sorts = 0, wrong = 0;
    for (int k = 0; k < 300; ++k) {
      Counting h(s);
      s.compute_forces(h);
      sorts += h.sorts;
      for (std::size_t g = 0; g < s.particles.size(); ++g) wrong += h.before[g] != 1 || h.after[g] != 1;
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(sorts, 2);  // several in the team's pass
  }
}

// The automatic time step (stiffest pair, closing pairs, closing band of
// the dry linear contacts, growth cap) is the same for any thread count.
TEST(Determinism, AutomaticTimeStepIsTheSameForOneAndTwoThreads) {
  System a, b;
  agitated_dense_system(a, 1);
  agitated_dense_system(b, 2);
  auto vv = test::make_verlet();
  std::vector<double> dta, dtb;
  for (System* s : {&a, &b}) {
    s->time_step.dt = 0.0;
    s->time_step.fraction = 0.1;
    s->time_step.dt_max = 1e-2;
    s->compute_forces();
    auto& dts = s == &a ? dta : dtb;
    for (int k = 0; k < 300; ++k) {
      s->update_time_step();
      dts.push_back(s->dt);
      dts.push_back(s->max_stiffness_over_mass());
      vv->step(*s);
    }
  }
  EXPECT_TRUE(same_bits(dta, dtb)) << "time steps differ";
  double dt_min = 1.0;
  for (std::size_t k = 0; k < dta.size(); k += 2) dt_min = std::min(dt_min, dta[k]);
  EXPECT_LT(dt_min, 1e-2);  // the bound acted
  expect_identical(a, b);
}

TEST(Determinism, TwoRunsGiveTheSameBits) {
  System a, b;
  agitated_dense_system(a, 2);
  agitated_dense_system(b, 2);
  run(a, 300);
  run(b, 300);
  expect_identical(a, b);
}

/// The per-pair forces go to the store only on the steps that are looked at
/// (System::store_pair_forces); on the others each thread keeps its grains'
/// sums to itself and the threads after the first store only the pairs of the
/// grains shared with an earlier thread.  None of it may change a bit: the
/// grains, the cell and the history, on one, two and three threads, and the
/// store's pair forces after a step that was looked at.
TEST(Determinism, PairForcesStoredOnlyWhenLookedAtChangeNoBit) {
  const int steps = 400;
  auto run_looking_every = [&](System& s, int every) {
    auto vv = test::make_verlet();
    for (int k = 0; k < steps; ++k) {
      s.store_pair_forces = every == 1 || k % every == every - 1 || k == steps - 1;
      vv->step(s);
    }
  };
  System a, b, c, d, e;
  agitated_dense_system(a, 1);
  agitated_dense_system(b, 1);
  agitated_dense_system(c, 2);
  agitated_dense_system(d, 3);
  agitated_dense_system(e, 2);
  c.select_store_bytes = d.select_store_bytes = 0;  // the selected store (large systems) here too
  run_looking_every(a, 1);
  for (System* s : {&b, &c, &d, &e}) run_looking_every(*s, 7);
  ASSERT_GT(a.neighbours.rebuilds(), 2);
  for (System* s : {&b, &c, &d, &e}) {
    SCOPED_TRACE(std::to_string(s->threads) + " thread(s), select_store_bytes " + std::to_string(s->select_store_bytes));
    expect_identical(a, *s);
    const ContactStore &p = a.contacts, &q = s->contacts;
    EXPECT_TRUE(same_bits(p.fx, q.fx) && same_bits(p.fy, q.fy) && same_bits(p.fz, q.fz) && same_bits(p.fn, q.fn))
        << "pair forces differ";
    EXPECT_TRUE(same_bits(p.tix, q.tix) && same_bits(p.tjz, q.tjz)) << "pair torques differ";
    EXPECT_TRUE(p.state == q.state) << "pair flags differ";
  }
}

/// The AVX-512 reach test and geometry (built with -march=native on a CPU
/// that has them) and the portable phases must give the same bits, pair for
/// pair: Hertz–Mindlin (history), damping, rolling and pivoting resistance
/// (history, at and below their thresholds) and menisci beyond contact
/// (reach > 0), on a moving cell, over several neighbour rebuilds and a
/// spatial sort.  Bitwise, not to a tolerance: the vector phases do the
/// portable phases' IEEE operations in the same order (no reassociation, no
/// contraction the other does not make), so any difference is a bug.
TEST(Determinism, VectorAndPortableForcePathsGiveTheSameBits) {
  if (!System::vector_path_compiled()) GTEST_SKIP() << "this build has no AVX-512 force path";
  auto build = [](System& s, bool vector_path) {
    auto g = test::random_grains(1200, 13.0, 0.4, 0.6, 21, false);
    Rng rng(5);
    for (auto& q : g) {
      q.v = {rng.normal(), rng.normal(), rng.normal()};
      q.w = {rng.normal(), rng.normal(), rng.normal()};
    }
    test::setup(s, {13, 13, 13}, g,
                {{"hertz", {{"E", 1e5}, {"nu", 0.3}}}, {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
                 {"rolling_pivoting", {{"K_R", 5.0}, {"mu_R", 0.01}, {"K_P_over_K_R", 0.4}, {"mu_P_over_mu_R", 2.5}}},
                 {"viscous", {{"zeta", 0.1}, {"zeta_roll", 0.01}}}, {"capillary_maugis", {{"V_m", 1e-3}, {"gamma", 1.0}}}},
                1.0, 0.2);
    s.max_overlap_fraction = 1.0;
    s.sort_interval = 2;
    s.dt = 2e-3;
    s.cell.set_isotropic_pressure(1.0);
    s.cell.mass = 10.0;
    s.vector_path = vector_path;
  };
  System a, b;
  build(a, true);
  build(b, false);
  run(a, 400);
  run(b, 400);
  ASSERT_GT(a.neighbours.rebuilds(), 2);
  ASSERT_GT(a.counts().touching, 100u);
  ASSERT_GT(a.counts().distant, 10u);
  ASSERT_GT(a.counts().sliding, 10u);
  std::size_t rolling = 0, rolling_elastic = 0;
  for (std::size_t p = 0; p < a.contacts.size(); ++p)
    if (a.contacts.state[p] & kTouching) ++((a.contacts.state[p] & kRolling) ? rolling : rolling_elastic);
  ASSERT_GT(rolling, 10u) << "contacts at the rolling threshold";
  ASSERT_GT(rolling_elastic, 10u) << "contacts below it";
  expect_identical(a, b);
  const Particles &p = a.particles, &q = b.particles;
  for (auto col : {&Particles::fx, &Particles::fy, &Particles::fz, &Particles::tx, &Particles::ty, &Particles::tz,
                   &Particles::wx, &Particles::wy, &Particles::wz})
    EXPECT_TRUE(same_bits(p.*col, q.*col)) << "grain forces, torques or spins differ";
  const ContactStore &c = a.contacts, &d = b.contacts;
  EXPECT_TRUE(c.state == d.state) << "pair flags differ";
  for (auto col : {&ContactStore::fx, &ContactStore::fy, &ContactStore::fz, &ContactStore::fn, &ContactStore::tix,
                   &ContactStore::tiy, &ContactStore::tiz, &ContactStore::tjx, &ContactStore::tjy, &ContactStore::tjz})
    EXPECT_TRUE(same_bits(c.*col, d.*col)) << "pair forces or torques differ";
  std::printf("[determinism] vector and portable paths: %zu contacts (%zu sliding, %zu at the rolling threshold), "
              "%zu menisci apart, %ld rebuilds: the same bits\n",
              a.counts().touching, a.counts().sliding, rolling, a.counts().distant, a.neighbours.rebuilds());
}

namespace {

/// A recipe with 1000 grains running long enough to be interrupted.
fs::path long_recipe(const std::string& name, const std::string& integrator = "velocity_verlet",
                     bool energy_budget = false) {
  const fs::path d = test::fresh_dir(name);
  std::string csv = "id,x,y,z,diameter\n";
  Rng rng(3);
  int id = 0;
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b)
      for (int c = 0; c < 10; ++c)
        csv += std::to_string(id++) + "," + std::to_string(1.0 * a + 0.5 + 0.02 * rng.normal()) + "," +
               std::to_string(1.0 * b + 0.5 + 0.02 * rng.normal()) + "," +
               std::to_string(1.0 * c + 0.5 + 0.02 * rng.normal()) + ",1.0\n";
  test::write_text(d / "grains.csv", csv);
  test::write_text(d / "recipe.json", R"({
  "integrator": {"name": ")" + integrator + R"("},
  "particles": {"file": "grains.csv", "density": 1.0},
  "cell": {"L": [10, 10, 10], "mass_factor": 0.1},
  "contact_laws": [{"law": "linear", "K_N": 1000.0, "mu": 0.3}, {"law": "viscous", "zeta": 0.05}],
  "time_step": {"fraction": 0.1, "dt_max": 0.01},
  "output": {"checkpoint_minutes": 0.002, "energy_budget": )" + (energy_budget ? "true" : "false") + R"(},
  "protocol": [{"protocol": "dynamics", "steps": 6000, "every": 10},
               {"protocol": "dynamics", "steps": 6000, "every": 10, "control": "pressure", "P": 5.0,
                "output": "compression.csv"}]
})");
  return d;
}

std::string bin() { return WETDEM_TEST_BINARY; }

/// Starts `wetdem run` in the background; returns its pid.
pid_t start(const fs::path& d, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    unsetenv("WETDEM_MODULE_PATH");
    const std::string r = (d / "recipe.json").string(), o = (d / out).string();
    execl(bin().c_str(), bin().c_str(), "run", r.c_str(), "--out", o.c_str(), "-q", (char*)nullptr);
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return st;
}

void interrupted_run_matches(int sig, const std::string& name, const std::string& integrator = "velocity_verlet",
                             bool energy_budget = false) {
  const fs::path d = long_recipe(name, integrator, energy_budget);
  auto ref = test::wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "ref").string() + " -q");
  ASSERT_EQ(ref.status, 0) << ref.output;
  // Interrupt once the second stage has written a checkpoint and some rows
  // (waiting up to 5 min: under ThreadSanitizer the first stage alone takes a minute).
  const pid_t pid = start(d, "cut");
  bool reached = false;
  for (int k = 0; k < 60000 && !reached; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::error_code ec;
    reached = fs::file_size(d / "cut/compression.csv", ec) > 20000 && !ec;
  }
  kill(pid, sig);
  const int st = wait_status(pid);
  if (sig == SIGKILL) {
    ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before it could be killed";
  } else {
    ASSERT_EQ(WEXITSTATUS(st), 3) << "a stop on request exits with status 3";
  }
  ASSERT_TRUE(reached) << "the second stage wrote no rows within 5 min";
  ASSERT_LT(fs::file_size(d / "cut/compression.csv"), fs::file_size(d / "ref/compression.csv"));
  auto res = test::wetdem_cli("run --resume " + (d / "cut").string() + " -q");
  ASSERT_EQ(res.status, 0) << res.output;
  EXPECT_EQ(test::read_text(d / "cut/dynamics.csv"), test::read_text(d / "ref/dynamics.csv"));
  EXPECT_EQ(test::read_text(d / "cut/compression.csv"), test::read_text(d / "ref/compression.csv"));
  EXPECT_NE(test::read_text(d / "cut/log.txt").find("resumed from"), std::string::npos);
  const std::string t = test::read_text(d / "ref/compression.csv");
  EXPECT_EQ(t.substr(0, t.find('\n')).find(",rebuilds,W_ext,K_trans,") != std::string::npos, energy_budget)
      << "the budget's columns at the end, with /output/energy_budget only";
}

}  // namespace

TEST(Determinism, KilledRunResumesToTheSameTimeSeries) { interrupted_run_matches(SIGKILL, "resume_kill"); }
TEST(Determinism, StoppedRunResumesToTheSameTimeSeries) { interrupted_run_matches(SIGTERM, "resume_term"); }
// the integrator modules' state (Gear's per-grain values, FIRE's α) goes through the checkpoint
TEST(Determinism, KilledGearRunResumesToTheSameTimeSeries) { interrupted_run_matches(SIGKILL, "resume_gear", "gear"); }
TEST(Determinism, KilledFireRunResumesToTheSameTimeSeries) { interrupted_run_matches(SIGKILL, "resume_fire", "fire"); }
// the energy budget's sums and its per-pair columns go through the checkpoint
TEST(Determinism, KilledRunWithTheEnergyBudgetResumesToTheSameTimeSeries) {
  interrupted_run_matches(SIGKILL, "resume_energy", "velocity_verlet", true);
}
