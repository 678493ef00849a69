// Triaxial shear (protocols/triaxial_shear) and the fabric (support/fabric):
// the critical-state friction of dry frictionless and frictional spheres, its
// independence of the rate, wet grains stronger than dry ones at small P*,
// the fabric's definitions, and a killed shear that resumes to the same table.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "glass_packing.hpp"
#include "memory_context.hpp"
#include "support/fabric.hpp"
#include "test_support.hpp"
#include "wetdem/energy.hpp"
#include "wetdem/io/csv.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/random.hpp"

using namespace wetdem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using test::glass_scales;
using test::kA;
using test::kLoose;
using test::with;
using Laws = std::vector<std::pair<std::string, json>>;

// The protocol's default I and half of it, and how close their critical q/p
// must be (measured 0.036; the standard error of each mean is about 0.02, and
// I = 1e-2 on E = 70 GPa grains raises q/p by 0.12); the excess of the wet
// q/p over the dry one at P* = 0.1.
constexpr double kDefaultI = 1e-3, kSlowI = 5e-4;
constexpr double kRateTolerance = 0.08;
constexpr double kWetExcess = 0.3;

Laws dry_laws(double mu) {
  Laws l = {{"hertz", {{"E", 7e8}, {"nu", 0.3}}}};
  if (mu > 0) l.push_back({"mindlin", {{"nu", 0.3}, {"mu", mu}}});
  l.push_back({"viscous", {{"zeta", 0.98}, {"zeta_roll", 1e-3}}});
  return l;
}

Laws wet_laws(double mu) {
  Laws l = dry_laws(mu);
  l.push_back({"capillary_maugis", {{"V_m", test::kVm}, {"gamma", test::kGamma}}});
  return l;
}

/// n soft glass beads (E = 0.7 GPa), diameters uniform in [0.8, 1.2] a, grown as a gas to Φ = 0.55
/// and compressed isotropically to P*.
void dense_sample(System& s, std::size_t n, const Laws& laws, double Pstar, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<test::Grain> g;
  for (std::size_t k = 0; k < n; ++k) g.push_back({{0, 0, 0}, 0.5 * kA * (0.8 + 0.4 * rng.uniform())});
  test::setup(s, {1, 1, 1}, g, laws, 2500.0, 0.2 * kA);
  s.time_step = TimeStepPolicy{0.0, 0.2, 1e-6};
  s.dt = 1e-8;
  test::MemoryContext c(s, glass_scales(), seed);
  test::run_protocol(c, "prepare_gas", {{"phi0", 0.55}});
  test::run_protocol(c, "compress", with(kLoose, {{"P_star_min", Pstar}, {"P_star_max", Pstar}, {"unload", false},
                                                  {"state_files", false}}));
}

struct Shear {
  std::vector<double> eps_a, eta, eps_v, I, ac;
  json summary;  // column -> value
};

Shear shear(System& s, double Pstar, double I, double max_strain) {
  test::MemoryContext c(s, glass_scales(), 3);
  test::run_protocol(c, "triaxial_shear", with(kLoose, {{"P_star", Pstar}, {"I", I}, {"max_strain", max_strain},
                                                        {"every", 0.005}, {"critical_fraction", 0.5},
                                                        {"state_files", false}}));
  const auto& t = c.table("triaxial.csv");
  Shear r{t.column("eps_a"), t.column("q_over_p"), t.column("eps_v"), t.column("I"), t.column("ac"), json::object()};
  const auto& sm = c.table("triaxial_summary.csv");
  for (std::size_t k = 0; k < sm.header.size(); ++k) r.summary[sm.header[k]] = std::stod(sm.rows.at(0).at(k));
  std::string msg;
  for (const auto& l : c.logs) msg += l + "\n";
  std::printf("%s", msg.c_str());
  return r;
}

double crit(const Shear& r) { return r.summary["q_over_p_crit"].get<double>(); }
double crit_std(const Shear& r) { return r.summary["q_over_p_crit_std"].get<double>(); }

// ---------------------------------------------------------------- fabric

TEST(Fabric, EigenvaluesOfASymmetricTensor) {
  // diag(3, 2, 1) rotated by 30 degrees about z: eigenvalues kept
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const Sym3 t = {3 * c * c + 2 * s * s, 3 * s * s + 2 * c * c, 1.0, 0.0, 0.0, (3 - 2) * c * s};
  const auto e = protocols::eigenvalues(t);
  EXPECT_NEAR(e[0], 3.0, 1e-12);
  EXPECT_NEAR(e[1], 2.0, 1e-12);
  EXPECT_NEAR(e[2], 1.0, 1e-12);
  const auto d = protocols::eigenvalues({0.2, 0.5, 0.3, 0, 0, 0});
  EXPECT_EQ(d[0], 0.5);
  EXPECT_EQ(d[2], 0.2);
}

TEST(Fabric, SimpleCubicLatticeIsIsotropicAndAChainIsNot) {
  // 27 grains on a cubic lattice, each touching its 6 neighbours: F = I/3, a = 0
  System s;
  std::vector<test::Grain> g;
  for (int k = 0; k < 27; ++k) g.push_back({{0.98 * (k % 3), 0.98 * ((k / 3) % 3), 0.98 * (k / 9)}, 0.5});
  test::setup(s, {2.94, 2.94, 2.94}, g, {{"linear", {{"K_N", 1e3}}}}, 1.0, 0.1);
  s.compute_forces();
  const auto f = protocols::measure_fabric(s);
  EXPECT_EQ(f.contacts.pairs, 81u);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.contacts.F[a], 1.0 / 3.0, 1e-12);
  for (int a = 3; a < 6; ++a) EXPECT_NEAR(f.contacts.F[a], 0.0, 1e-12);
  EXPECT_NEAR(f.contacts.anisotropy(), 0.0, 1e-12);
  EXPECT_EQ(f.menisci.pairs, 0u) << "no cohesive law, no meniscus";
  // all contact forces equal: f/<|f|> = 1 (to rounding), on the edge of two bins
  const auto h = protocols::force_histogram(s);
  EXPECT_EQ(h.contacts, 81u);
  const std::size_t bin = static_cast<std::size_t>(std::lround((1.0 - h.kForceMin) / h.kForceBin));
  EXPECT_EQ(h.count[bin - 1] + h.count[bin], 81u);

  // a chain along x: F = e_x e_x, F1 - F3 = 1, a = 5/2, F_q = 1
  System c;
  test::setup(c, {2.94, 20, 20}, {{{0, 5, 5}, 0.5}, {{0.98, 5, 5}, 0.5}, {{1.96, 5, 5}, 0.5}},
              {{"linear", {{"K_N", 1e3}}}}, 1.0, 0.1);
  c.compute_forces();
  const auto fc = protocols::measure_fabric(c);
  EXPECT_EQ(fc.contacts.pairs, 3u);
  EXPECT_NEAR(fc.contacts.F[0], 1.0, 1e-12);
  EXPECT_NEAR(fc.contacts.anisotropy(), 2.5, 1e-12);
  EXPECT_NEAR(fc.contacts.deviator(), 1.0, 1e-12);
}

// ---------------------------------------------------------------- critical states
//
// Soft glass (E = 0.7 GPa, κ ≈ 1e3 at P* = 10: still rigid grains, and 4.6
// times fewer steps than E = 70 GPa), N = 250, P* = 10, ε_a up to 0.2, the
// critical state over its second half.  Measured (docs/strength.md): μ = 0.3
// q/p = 0.72 ± 0.07, 0.77 ± 0.04, 0.76 ± 0.05, 0.73 ± 0.04 at I = 5e-3, 2e-3,
// 1e-3, 5e-4 (± the standard deviation over the rows); μ = 0: 0.29, 0.24,
// 0.18, 0.26 ± 0.07, i.e. sin φ = 3 (q/p)/(6 + q/p) ≈ 0.1 (Peyneau & Roux
// 2008: φ ≈ 6° for frictionless spheres) and ≈ 0.33 for μ = 0.3.

/// sin φ of a triaxial compression at stress ratio q/p.
double sin_phi(double eta) { return 3.0 * eta / (6.0 + eta); }

/// The frictional sample and its shear at the default I, shared by two tests.
struct Frictional {
  fs::path checkpoint;
  Shear at_default;
};
const Frictional& frictional() {
  static const Frictional f = [] {
    Frictional r;
    System s;
    dense_sample(s, 250, dry_laws(0.3), 10.0, 22);
    r.checkpoint = test::fresh_dir("triaxial_rate") / "dense.bin";
    io::CheckpointWriter w;
    io::save_system(w, s);
    w.commit(r.checkpoint);
    r.at_default = shear(s, 10.0, kDefaultI, 0.2);
    return r;
  }();
  return f;
}

TEST(TriaxialShear, DryFrictionlessSpheresHaveASmallCriticalFriction) {
  System s;
  dense_sample(s, 250, dry_laws(0.0), 10.0, 21);
  const Shear r = shear(s, 10.0, kDefaultI, 0.2);
  ASSERT_GE(r.eps_a.size(), 41u);
  EXPECT_NEAR(r.eps_a.back(), 0.2, 1e-4) << "the last row is the first step past max_strain";
  EXPECT_NEAR(r.eta.front(), 0.0, 0.02) << "starts isotropic";
  EXPECT_GT(sin_phi(crit(r)), 0.03) << "q/p = " << crit(r);
  EXPECT_LT(sin_phi(crit(r)), 0.17) << "q/p = " << crit(r);
  // no dilatancy (Peyneau & Roux 2008): measured |eps_v| < 0.006
  EXPECT_LT(std::abs(r.eps_v.back()), 0.015);
  EXPECT_GT(r.ac.back(), 0.03) << "the contact network becomes anisotropic";
}

TEST(TriaxialShear, DryFrictionalSpheresAreStrongerAndDilate) {
  const Shear& r = frictional().at_default;
  EXPECT_GT(sin_phi(crit(r)), 0.26) << "q/p = " << crit(r);
  EXPECT_LT(sin_phi(crit(r)), 0.42) << "q/p = " << crit(r);
  EXPECT_GT(r.summary["q_over_p_peak"].get<double>(), crit(r)) << "a dense sample peaks";
  EXPECT_LT(r.eps_v.back(), -0.02) << "a dense frictional packing dilates";
  EXPECT_GT(r.ac.back(), 0.1) << "the contact network becomes anisotropic";
  EXPECT_NEAR(r.summary["I_crit"].get<double>(), kDefaultI, 0.2 * kDefaultI) << "the inertial number reached";
}

TEST(TriaxialShear, CriticalFrictionDoesNotDependOnTheRateBelowTheDefault) {
  const Frictional& f = frictional();
  System s;
  test::setup(s, {1, 1, 1}, std::vector<test::Grain>(250, test::Grain{{0, 0, 0}, 0.5 * kA}), dry_laws(0.3), 2500.0,
              0.2 * kA);
  s.time_step = TimeStepPolicy{0.0, 0.2, 1e-6};
  io::load_system(io::CheckpointReader(f.checkpoint), s);
  const Shear slow = shear(s, 10.0, kSlowI, 0.2);
  EXPECT_NEAR(crit(slow), crit(f.at_default), kRateTolerance)
      << "I = " << kDefaultI << ": " << crit(f.at_default) << " +- " << crit_std(f.at_default) << ", I = " << kSlowI
      << ": " << crit(slow) << " +- " << crit_std(slow);
}

TEST(TriaxialShear, WetGrainsAreStrongerThanDryOnesAtSmallPstar) {
  double eta[2];
  for (int wet = 0; wet < 2; ++wet) {
    System s;
    dense_sample(s, 250, wet ? wet_laws(0.3) : dry_laws(0.3), 0.1, 23);
    eta[wet] = crit(shear(s, 0.1, 2e-3, 0.1));
  }
  EXPECT_GT(eta[1], eta[0] + kWetExcess) << "dry " << eta[0] << ", wet " << eta[1];
}

// ---------------------------------------------------------------- resume

std::string without_column(const std::string& text, int skip) {
  std::string out, line;
  std::stringstream ss(text);
  while (std::getline(ss, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (int c = 0; std::getline(ls, cell, ','); ++c)
      if (c != skip) out += cell + ",";
    out += "\n";
  }
  return out;
}

/// 60 wet grains grown at phi0 = 0.55, one compress level at P* = 1, then a
/// fast shear (I = 0.02) to eps_a = 0.2 with a row every 0.002.
json small_wet_shear() {
  json r = {{"seed", 5},
            {"particles", {{"count", 60}, {"diameter", {{"distribution", "uniform"}, {"min", 0.8 * kA}, {"max", 1.2 * kA}}},
                           {"density", 2500}}},
            {"contact_laws", json::array()},
            {"time_step", {{"fraction", 0.2}, {"dt_max", 1e-6}}},
            {"scales", {{"a", kA}}},
            {"output", {{"checkpoint_minutes", 0.0002}, {"vtk", false}, {"xyz", false}, {"plots", false}}},
            {"protocol",
             {{{"protocol", "prepare_gas"}, {"phi0", 0.55}},
              with(kLoose, {{"protocol", "compress"}, {"P_star_min", 1.0}, {"P_star_max", 1.0}, {"unload", false}}),
              with(kLoose, {{"protocol", "triaxial_shear"}, {"P_star", 1.0}, {"I", 0.02}, {"max_strain", 0.2},
                            {"every", 0.002}})}}};
  for (const auto& [name, params] : wet_laws(0.3)) r["contact_laws"].push_back(with(params, {{"law", name}}));
  return r;
}

TEST(TriaxialShear, KilledShearResumesToTheSameTable) {
  const fs::path d = test::fresh_dir("triaxial_resume");
  const json r = small_wet_shear();
  test::write_text(d / "shear.json", r.dump(2));
  auto ref = test::wetdem_cli("run " + (d / "shear.json").string() + " --out " + (d / "ref").string() + " -q");
  ASSERT_EQ(ref.status, 0) << ref.output;
  const std::string bin = WETDEM_TEST_BINARY;
  const pid_t pid = fork();
  if (pid == 0) {
    unsetenv("WETDEM_MODULE_PATH");
    std::string a[] = {"run", (d / "shear.json").string(), "--out", (d / "cut").string(), "-q"};
    char* argv[] = {const_cast<char*>(bin.c_str()), a[0].data(), a[1].data(), a[2].data(), a[3].data(), a[4].data(),
                    nullptr};
    execv(bin.c_str(), argv);
    _exit(127);
  }
  // killed (SIGKILL) at the first checkpoint written after the 10th row of the shear
  const fs::path table = d / "cut" / "triaxial.csv", ck = d / "cut" / "checkpoint.bin";
  fs::file_time_type seen{};
  bool rows = false;
  for (int k = 0; k < 60000; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::error_code ec;
    if (!rows) {
      const std::string c = fs::exists(table) ? test::read_text(table) : "";
      rows = std::count(c.begin(), c.end(), '\n') >= 11;  // the header and 10 rows
      if (rows) seen = fs::last_write_time(ck, ec);
    } else if (fs::last_write_time(ck, ec) != seen) {
      break;
    }
  }
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st)) << "the shear ended before it could be killed";
  auto res = test::wetdem_cli("run --resume " + (d / "cut").string() + " -q");
  ASSERT_EQ(res.status, 0) << res.output;
  // it resumed within the shear, after its 10th row
  const std::string log = test::read_text(d / "cut/log.txt");
  const auto at = log.find("(stage 2, step ");
  ASSERT_NE(at, std::string::npos) << log;
  const long resumed = std::stol(log.substr(at + 15));
  const std::string ref_rows = test::read_text(d / "ref/triaxial.csv");
  std::stringstream ls(ref_rows);
  std::string line;
  std::vector<long> row_steps;
  for (std::getline(ls, line); std::getline(ls, line);) {  // column 15: step
    std::stringstream cs(line);
    std::string cell;
    for (int c = 0; c < 15; ++c) std::getline(cs, cell, ',');
    row_steps.push_back(std::stol(cell));
  }
  ASSERT_GE(row_steps.size(), 11u);
  EXPECT_GE(resumed, row_steps[9]) << "resumed before the 10th row of the shear";
  for (const char* f : {"triaxial.csv", "triaxial_summary.csv", "triaxial_forces.csv"})
    EXPECT_EQ(test::read_text(d / "cut" / f), test::read_text(d / "ref" / f)) << f;
  // the compression level before it (wall_s, column 14, depends on the machine)
  EXPECT_EQ(without_column(test::read_text(d / "cut/curve.csv"), 13),
            without_column(test::read_text(d / "ref/curve.csv"), 13));
  const std::string summary = test::read_text(d / "ref/triaxial_summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 2) << summary;
}


// With /output/energy_budget each row of triaxial.csv ends with the budget of
// its strain increment (the first row: zeros), and the budget closes there.
TEST(TriaxialShear, EachRowHoldsTheEnergyBudgetOfItsIncrement) {
  const fs::path d = test::fresh_dir("triaxial_energy");
  json r = small_wet_shear();
  r["output"]["energy_budget"] = true;
  test::write_text(d / "shear.json", r.dump(2));
  auto run = test::wetdem_cli("run " + (d / "shear.json").string() + " --out " + (d / "out").string() + " -q");
  ASSERT_EQ(run.status, 0) << run.output;
  const io::CsvData t = io::read_csv(d / "out/triaxial.csv");
  const std::vector<std::string>& names = EnergyBudget::column_names();
  const long w = t.column("W_ext"), res = t.column("E_residual"), ea = t.column("eps_a");
  ASSERT_GE(w, 0);
  ASSERT_EQ(res, static_cast<long>(t.header.size()) - 1) << "the budget ends the row";
  ASSERT_EQ(t.header.size() - names.size(), static_cast<std::size_t>(w));
  ASSERT_GE(t.rows.size(), 50u);
  // the first row: no work nor dissipation yet (the state terms are the energies of the state)
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == "W_ext" || names[k][0] == 'D' || names[k] == "E_residual")
      EXPECT_EQ(std::stod(t.rows[0][w + k]), 0.0) << names[k];
  double work = 0, worst = 0;
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    const double W = std::stod(t.rows[i][w]);
    double flows = std::abs(W);  // what went in and out over the increment
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k][0] == 'D') flows += std::abs(std::stod(t.rows[i][w + k]));
    ASSERT_GT(flows, 0) << "row " << i << " has no budget";
    worst = std::max(worst, std::abs(std::stod(t.rows[i][res])) / flows);
    work += W;
  }
  EXPECT_GT(work, 0) << "the shear works on the sample";
  EXPECT_LT(worst, 1e-4) << "worst |E_residual| of an increment over its work and dissipation";
  std::cout << "worst relative residual of an increment: " << worst << ", rows " << t.rows.size()
            << ", eps_a to " << t.rows.back()[ea] << "\n";
}

}  // namespace
