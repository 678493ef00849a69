// The stage loop (see wetdem/run/stage_loop.hpp).
#include "wetdem/run/stage_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/format.hpp"
#include "wetdem/system.hpp"

namespace wetdem::io {

namespace {

/// One step: the time-step policy, then the integrator.  `observed`: a check
/// follows, so the pair forces go to the store.
void advance(System& s, Integrator& integrator, bool observed) {
  struct Restore {  // back to the default, also when the step throws
    System& s;
    ~Restore() { s.store_pair_forces = true; }
  } restore{s};
  s.store_pair_forces = observed;
  s.update_time_step();
  integrator.step(s);
}

bool at_check(const Protocol& p, std::int64_t step) {
  const long long every = p.check_every();
  return (step - p.check_origin()) % every == 0;
}

}  // namespace

bool run_stage(Protocol& p, StageHost& host, LoopPosition& pos, std::int64_t max_steps) {
  RunContext& ctx = host.context();
  System& s = ctx.system();
  const std::int64_t stop_at = max_steps >= std::numeric_limits<std::int64_t>::max() - s.step
                                   ? std::numeric_limits<std::int64_t>::max()
                                   : s.step + std::max<std::int64_t>(max_steps, 0);
  if (!pos.begun) {
    p.begin(ctx);
    pos.begun = true;
  }
  for (;;) {
    if (p.done(s)) break;
    if (pos.check_pending || (s.step != pos.continued_at && at_check(p, s.step))) {
      if (!s.forces_valid) s.compute_forces();
      const Protocol::Verdict v = p.check(ctx);
      if (v == Protocol::Verdict::Done) break;
      pos.check_pending = v == Protocol::Verdict::Checkpoint;
      if (pos.check_pending) {
        host.safe_point(p, true);
        continue;
      }
      pos.continued_at = s.step;
      host.safe_point(p, false);
    }
    if (s.step >= stop_at) return false;  // the budget is spent: the caller looks at this state
    if (!s.forces_valid) s.compute_forces();
    advance(s, host.integrator(), s.step + 1 == stop_at || at_check(p, s.step + 1));
  }
  p.end(ctx);
  pos = LoopPosition{};
  return true;
}

std::string progress_text(const StageProgress& p, double rate, double stage_seconds) {
  std::string line = p.status;
  line += " | " + std::to_string(static_cast<long long>(std::llround(std::isfinite(rate) ? rate : 0.0))) + " steps/s";
  double eta = std::numeric_limits<double>::quiet_NaN();
  if (std::isfinite(p.steps_left))
    eta = p.steps_left / std::max(rate, 1e-9);
  else if (std::isfinite(p.fraction) && p.fraction > 0)
    eta = stage_seconds * (1.0 - p.fraction) / p.fraction;
  if (!std::isnan(eta)) line += " | ETA " + duration_text(eta);
  return line;
}

}  // namespace wetdem::io
