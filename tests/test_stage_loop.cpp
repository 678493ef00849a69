// The stage loop (io::run_stage): when it checks, which steps it observes,
// what a Checkpoint verdict and a resume do, and that it steps exactly like
// velocity Verlet driven by hand.
#include <gtest/gtest.h>

#include <cstring>

#include "memory_context.hpp"
#include "test_support.hpp"
#include "wetdem/run/stage_loop.hpp"
#include "wetdem/system.hpp"

using namespace wetdem;

namespace {

/// Two linear grains in a box, moving towards each other.
void two_grains(System& s) {
  std::vector<test::Grain> g = {{{1.0, 2.0, 2.0}, 0.5, {0.3, 0, 0}}, {{1.999, 2.0, 2.0}, 0.5, {-0.3, 0, 0}}};
  test::setup(s, {4, 4, 4}, g, {{"linear", {{"K_N", 1e3}}}}, 1.0, 0.2);
  s.time_step.fraction = 0.1;  // automatic: the contact is resolved
  s.time_step.dt_max = 1e-3;
}

/// Checks every 4 steps from step 2; a "level" ends at step 10 (Checkpoint);
/// then checks every 3 steps from there; done at step 20.
class Scripted final : public Protocol {
 public:
  std::vector<std::int64_t> checks, observed;
  std::vector<std::string> events;
  bool level_ended = false;
  void begin(RunContext& ctx) override { events.push_back("begin@" + std::to_string(ctx.system().step)); }
  bool done(const System& s) const override { return s.step >= 20; }
  long long check_every() const override { return level_ended ? 3 : 4; }
  long long check_origin() const override { return level_ended ? 10 : 2; }
  Verdict check(RunContext& ctx) override {
    const System& s = ctx.system();
    EXPECT_TRUE(s.forces_valid);
    checks.push_back(s.step);
    if (s.step == 10 && !level_ended) {
      level_ended = true;
      return Verdict::Checkpoint;
    }
    return Verdict::Continue;
  }
  void end(RunContext& ctx) override { events.push_back("end@" + std::to_string(ctx.system().step)); }
};

/// A host that only steps (velocity Verlet) and counts the level ends.
struct Host final : io::StageHost {
  test::MemoryContext& c;
  std::unique_ptr<Integrator> vv = test::make_verlet();
  int level_ends = 0;
  explicit Host(test::MemoryContext& m) : c(m) {}
  RunContext& context() override { return c; }
  Integrator& integrator() override { return *vv; }
  void safe_point(const Protocol&, bool level_end) override { level_ends += level_end; }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(StageLoop, ChecksOnItsScheduleAndAgainAfterACheckpointVerdict) {
  System s;
  two_grains(s);
  test::MemoryContext c(s, Scales{}, 1);
  Scripted p;
  c.run(p);
  // at once when the stage begins (step 0), then 2 + 4k, then 10 again after
  // the Checkpoint verdict, then 10 + 3k; none at 20 (done first).
  EXPECT_EQ(p.checks, (std::vector<std::int64_t>{0, 2, 6, 10, 10, 13, 16, 19}));
  EXPECT_EQ(p.events, (std::vector<std::string>{"begin@0", "end@20"}));
  EXPECT_EQ(c.level_ends, 1);
  EXPECT_EQ(s.step, 20);
}

TEST(StageLoop, AResumedLoopDoesNotRepeatAContinueCheck) {
  System s;
  two_grains(s);
  test::MemoryContext c(s, Scales{}, 1);
  Scripted p;
  // As if resumed from a checkpoint written after the check at step 0 said Continue.
  io::LoopPosition pos;
  pos.check_pending = false;
  pos.continued_at = 0;
  Host host(c);
  io::run_stage(p, host, pos);
  EXPECT_EQ(p.checks, (std::vector<std::int64_t>{2, 6, 10, 10, 13, 16, 19}));
  EXPECT_TRUE(pos.check_pending) << "reset for the next stage";
}

// The loop's steps are velocity Verlet's with the time-step policy, bit for
// bit, whatever the stage's check schedule (only the pair forces' storage
// differs between observed and unobserved steps).
TEST(StageLoop, StepsAreTheIntegratorsBitForBit) {
  System a, b;
  two_grains(a);
  two_grains(b);
  test::MemoryContext c(a, Scales{}, 1);
  Scripted p;
  c.run(p);
  auto vv = test::make_verlet();
  b.compute_forces();
  for (int k = 0; k < 20; ++k) {
    b.update_time_step();
    vv->step(b);
  }
  ASSERT_EQ(a.step, b.step);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(std::memcmp(&a.particles.vx[k], &b.particles.vx[k], sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.particles.sx[k], &b.particles.sx[k], sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.particles.fx[k], &b.particles.fx[k], sizeof(double)), 0);
  }
  EXPECT_GT(a.time, 0.0);
  EXPECT_LT(a.particles.vx[0], 0.3) << "the grains met (the test steps through a contact)";
}

// With a step budget the loop returns between two steps, after the checks of
// the step reached, and continues from its position: the same checks, one
// begin(), the same bits as in one go; the step that ends a budget stores the
// pair forces, so that they are current when the caller looks.
TEST(StageLoop, ABudgetReturnsBetweenStepsAndContinuesWithTheSameBits) {
  System a, b, c;
  two_grains(a);
  two_grains(b);
  two_grains(c);
  test::MemoryContext ca(a, Scales{}, 1), cb(b, Scales{}, 1);
  Scripted pa, pb;
  ca.run(pa);
  Host host(cb);
  io::LoopPosition pos;
  EXPECT_FALSE(io::run_stage(pb, host, pos, 0)) << "a budget of 0: begin and the checks of step 0, no step";
  EXPECT_EQ(b.step, 0);
  EXPECT_EQ(pb.checks, (std::vector<std::int64_t>{0}));
  std::vector<std::int64_t> returned_at;
  auto vv = test::make_verlet();  // c: every step stores the pair forces
  c.compute_forces();
  while (!io::run_stage(pb, host, pos, 3)) {
    returned_at.push_back(b.step);
    ASSERT_TRUE(pos.begun && b.forces_valid);
    while (c.step < b.step) {
      c.update_time_step();
      vv->step(c);
    }
    EXPECT_TRUE(same_bits(b.contacts.fn[0], c.contacts.fn[0]) && same_bits(b.contacts.fx[0], c.contacts.fx[0]))
        << "the pair forces at step " << b.step;
  }
  EXPECT_EQ(returned_at, (std::vector<std::int64_t>{3, 6, 9, 12, 15, 18}));
  EXPECT_NE(c.contacts.fn[0], 0.0) << "the grains touch";
  EXPECT_EQ(pb.checks, pa.checks);
  EXPECT_EQ(pb.events, pa.events) << "begin() once, end() once";
  EXPECT_EQ(host.level_ends, 1);
  EXPECT_FALSE(pos.begun) << "reset for the next stage";
  ASSERT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.time, b.time));
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(same_bits(a.particles.sx[k], b.particles.sx[k]));
    EXPECT_TRUE(same_bits(a.particles.vx[k], b.particles.vx[k]));
    EXPECT_TRUE(same_bits(a.particles.fx[k], b.particles.fx[k]));
  }
}
