// Two options of `compress` (issue 18, hypotheses 6 and 7): a linear ramp of
// the pressure between levels (`ramp_steps`) and a hold after the criteria
// are met (`hold_factor`).  The ramp sets the target P of every step on it;
// a held level lasts (1 + f) times the steps its criteria needed; absent or
// zero, both leave the run as it was; a run stopped on a ramp or in a hold
// resumes bit for bit.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cli.hpp"
#include "glass_packing.hpp"
#include "memory_context.hpp"
#include "test_support.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/run/stage_loop.hpp"

using namespace wetdem;
using namespace wetdem::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kN = 100;

/// 100 glass beads aggregated from Φ0 = 0.45 and compressed to P* = 1 (loose
/// tolerances), saved once for every test.
const fs::path& dense_packing() {
  static const fs::path file = [] {
    System s;
    glass_system(s, kN);
    MemoryContext c(s, glass_scales(), 11);
    run_protocol(c, "prepare_gas", {{"phi0", 0.45}});
    run_protocol(c, "aggregate", with(kLoose, {{"check_every", 1000}}));
    run_protocol(c, "compress", with(kLoose, {{"P_star_min", 1.0}, {"P_star_max", 1.0}, {"unload", false}}));
    const fs::path f = fresh_dir("ramp_hold") / "dense.bin";
    io::CheckpointWriter w;
    io::save_system(w, s);
    w.commit(f);
    return f;
  }();
  return file;
}

void load_packing(System& s) {
  glass_system(s, kN);
  io::load_system(io::CheckpointReader(dense_packing()), s);
}

/// P* 2 → 4 → 8 → 4 → 2, loose tolerances, checks every 100 steps.
json ladder(const json& more) {
  return with(with(kLoose, {{"P_star_min", 2.0}, {"P_star_max", 8.0}, {"factor", 2.0}, {"check_every", 100},
                            {"state_files", false}, {"forces", ""}}),
              more);
}

/// compress, recording the cell's targets after every check: between two
/// checks nothing else changes them, so these are the targets of every step.
class Recorder final : public Protocol {
 public:
  explicit Recorder(std::unique_ptr<Protocol> p) : p_(std::move(p)) {}
  struct Check {
    std::int64_t step;
    std::array<double, 3> target;
    Verdict verdict;
  };
  std::vector<Check> checks;

  std::vector<TableSpec> tables() const override { return p_->tables(); }
  void begin(RunContext& c) override { p_->begin(c); }
  bool done(const System& s) const override { return p_->done(s); }
  long long check_every() const override { return p_->check_every(); }
  long long check_origin() const override { return p_->check_origin(); }
  Verdict check(RunContext& c) override {
    const Verdict v = p_->check(c);
    checks.push_back({c.system().step, c.system().cell.target_stress, v});
    return v;
  }
  StageProgress progress(const System& s) const override { return p_->progress(s); }
  void end(RunContext& c) override { p_->end(c); }

 private:
  std::unique_ptr<Protocol> p_;
};

/// The rows of curve.csv without wall_s, the only cell that depends on the machine.
std::vector<std::vector<std::string>> rows_without_wall(const MemoryTable& t) {
  std::size_t w = 0;
  while (w < t.header.size() && t.header[w] != "wall_s") ++w;
  EXPECT_LT(w, t.header.size());
  std::vector<std::vector<std::string>> out = t.rows;
  for (auto& r : out) r.erase(r.begin() + static_cast<long>(w));
  return out;
}

struct Curve {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Curve run_ladder(const json& params) {
  System s;
  load_packing(s);
  MemoryContext c(s, glass_scales(), 3);
  run_protocol(c, "compress", ladder(params));
  const MemoryTable& t = c.table("curve.csv");
  return {t.header, rows_without_wall(t)};
}

TEST(CompressRamp, TheTargetFollowsALinearRampFromLevelToLevel) {
  const long R = 250;  // not a multiple of the check period
  System s;
  load_packing(s);
  MemoryContext c(s, glass_scales(), 3);
  Recorder rec(make_protocol("compress", ladder({{"ramp_steps", R}})));
  c.run(rec);
  const Scales sc = glass_scales();
  const double Pstar[5] = {2, 4, 8, 4, 2};
  const MemoryTable& t = c.table("curve.csv");
  ASSERT_EQ(t.rows.size(), 5u);
  const std::vector<double> level_steps = t.column("steps");
  std::size_t q = 0;  // the first check of a level
  for (int level = 0; level < 5; ++level) {
    const double P1 = sc.P_from_star(Pstar[level]);
    // the first level's ramp starts from the pressure measured when the stage
    // began, that of the packing equilibrated at P* = 1 (to tol_stress = 1e-3)
    const double P0 = level > 0 ? sc.P_from_star(Pstar[level - 1]) : (R * rec.checks[0].target[0] - P1) / (R - 1);
    if (level == 0) {
      EXPECT_NEAR(P0, sc.P_from_star(1.0), 1e-3 * sc.P_from_star(1.0));
    }
    const std::int64_t S = rec.checks[q].step;
    // a check at every step of the ramp, each setting the target of the next step
    for (long n = 0; n < R; ++n, ++q) {
      ASSERT_LT(q, rec.checks.size());
      const auto& k = rec.checks[q];
      ASSERT_EQ(k.step, S + n) << "level " << level;
      ASSERT_EQ(k.verdict, Protocol::Verdict::Continue) << "no criterion is looked at on the ramp";
      const double expect = P0 + (P1 - P0) * double(n + 1) / double(R);
      for (int a = 0; a < 3; ++a) {
        ASSERT_NEAR(k.target[a], expect, 1e-12 * P1) << "level " << level << ", step " << n;
      }
      if (n == R - 1) {
        EXPECT_EQ(k.target[0], P1) << "the ramp ends exactly at the level's P";
      }
    }
    // then the usual criteria, every 100 steps from the level's start, at the level's P
    for (; rec.checks[q].verdict != Protocol::Verdict::Checkpoint; ++q) {
      EXPECT_EQ((rec.checks[q].step - S) % 100, 0);
      EXPECT_EQ(rec.checks[q].target[0], P1);
    }
    EXPECT_EQ(level_steps[level], double(rec.checks[q].step - S));
    EXPECT_GE(rec.checks[q].step - S, 300) << "the criteria are met after the ramp (at a multiple of 100)";
    ++q;
  }
  EXPECT_EQ(t.column("P_star"), std::vector<double>({2, 4, 8, 4, 2}));
}

TEST(CompressRamp, ZeroOrAbsentIsTheJump) {
  const Curve none = run_ladder(json::object());
  const Curve zero = run_ladder({{"ramp_steps", 0}, {"hold_factor", 0.0}});
  EXPECT_EQ(zero.header, none.header);
  EXPECT_EQ(zero.rows, none.rows);
  const Curve ramp = run_ladder({{"ramp_steps", 300}});
  EXPECT_NE(ramp.rows, none.rows);
}

TEST(CompressHold, AHeldLevelLastsOnePlusFTimesItsCriteriasSteps) {
  const double f = 1.5;
  const Curve jump = run_ladder(json::object());
  const Curve held = run_ladder({{"hold_factor", f}});
  ASSERT_EQ(held.header.size(), jump.header.size() + 2) << "two columns more, at the end";
  EXPECT_EQ(std::vector<std::string>(held.header.begin(), held.header.end() - 2), jump.header);
  EXPECT_EQ(held.header.end()[-2], "steps_met");
  EXPECT_EQ(held.header.end()[-1], "e_met");
  ASSERT_EQ(held.rows.size(), 5u);
  const std::size_t steps = 11, e = 4;  // (wall_s removed after them)
  ASSERT_EQ(jump.header[steps], "steps");
  ASSERT_EQ(jump.header[e], "e");
  // up to the criteria, the first level is the same run
  EXPECT_EQ(held.rows[0].end()[-2], jump.rows[0][steps]);
  EXPECT_EQ(held.rows[0].end()[-1], jump.rows[0][e]);
  for (std::size_t k = 0; k < 5; ++k) {
    const double n_met = std::stod(held.rows[k].end()[-2]), n = std::stod(held.rows[k][steps]);
    EXPECT_GT(n_met, 0) << "level " << k;
    EXPECT_GE(n, (1 + f) * n_met) << "level " << k;
    EXPECT_LT(n, (1 + f) * n_met + 100) << "level " << k << ": within one check period";
    // the packing is dense and at equilibrium: the hold moves e by no more than the criteria allow
    EXPECT_NEAR(std::stod(held.rows[k][e]), std::stod(held.rows[k].end()[-1]), 2e-3) << "level " << k;
  }
}

// ---------------------------------------------------------------- resume

/// A host that stops the stage (as a stop request would) at the first safe
/// point whose progress text contains `when`, keeping what a checkpoint keeps.
class StoppingHost final : public RunContext, private io::StageHost {
 public:
  struct Stopped {};
  StoppingHost(System& s, const Protocol& p, std::string when) : s_(s), vv_(make_verlet()), when_(std::move(when)) {
    for (const TableSpec& t : p.tables()) tables[t.name].header = t.header;
  }
  void run(Protocol& p, io::LoopPosition& pos) {
    pos_ = &pos;
    io::run_stage(p, *this, pos);
  }
  System& system() override { return s_; }
  const Scales& scales() const override { return sc_; }
  std::uint64_t seed() const override { return 3; }
  const fs::path& output_dir() const override { return dir_; }
  MemoryTable& table(const std::string& name) override { return tables.at(name); }
  void log(const std::string&) override {}
  void write_state(const std::string&, double) override {}

  std::map<std::string, MemoryTable> tables;
  // the checkpoint
  fs::path system_file;
  StateRecord stage, integrator_state;
  io::LoopPosition pos;
  std::size_t rows = 0;
  std::string status;

 private:
  RunContext& context() override { return *this; }
  Integrator& integrator() override { return *vv_; }
  void safe_point(const Protocol& p, bool level_end) override {
    if (level_end || when_.empty()) return;
    status = p.progress(s_).status;
    if (status.find(when_) == std::string::npos) return;
    system_file = fresh_dir("ramp_hold_stop") / "system.bin";
    io::CheckpointWriter w;
    io::save_system(w, s_);
    w.commit(system_file);
    stage = p.save_state();
    integrator_state = vv_->save_state();
    pos = *pos_;
    rows = tables.at("curve.csv").rows.size();
    throw Stopped{};
  }
  System& s_;
  std::unique_ptr<Integrator> vv_;
  Scales sc_ = glass_scales();
  std::string when_;
  fs::path dir_ = "memory";
  io::LoopPosition* pos_ = nullptr;
};

/// Stops the ladder at `when`, resumes it in a new System and stage, and
/// compares the curve with the uninterrupted one.
void stopped_ladder_resumes(const json& params, const std::string& when) {
  const Curve ref = run_ladder(params);
  System s;
  load_packing(s);
  auto p = make_protocol("compress", ladder(params));
  StoppingHost h(s, *p, when);
  io::LoopPosition pos;
  EXPECT_THROW(h.run(*p, pos), StoppingHost::Stopped) << "never at '" << when << "'";
  ASSERT_FALSE(h.system_file.empty());
  ASSERT_LT(h.rows, ref.rows.size());
  System s2;
  glass_system(s2, kN);
  io::load_system(io::CheckpointReader(h.system_file), s2);
  auto p2 = make_protocol("compress", ladder(params));
  p2->load_state(h.stage);
  StoppingHost h2(s2, *p2, "");
  h2.tables.at("curve.csv").rows.assign(h.tables.at("curve.csv").rows.begin(),
                                        h.tables.at("curve.csv").rows.begin() + static_cast<long>(h.rows));
  io::LoopPosition pos2 = h.pos;
  pos2.begun = false;  // as a checkpoint carries it: the resumed stage begins again
  h2.run(*p2, pos2);
  EXPECT_EQ(rows_without_wall(h2.tables.at("curve.csv")), ref.rows) << "stopped at: " << h.status;
}

TEST(CompressRamp, StoppedOnARampResumesBitForBit) {
  stopped_ladder_resumes({{"ramp_steps", 250}, {"hold_factor", 1.0}}, "load 2/5 P*=4 | ramp 120/");
}

TEST(CompressHold, StoppedInAHoldResumesBitForBit) {
  stopped_ladder_resumes({{"ramp_steps", 250}, {"hold_factor", 1.0}}, "load 3/5 P*=8 | hold ");
}

}  // namespace
