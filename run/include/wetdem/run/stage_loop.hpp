// wetdem/run/stage_loop.hpp — the one loop that drives a protocol stage.
//
// run_stage() calls the stage's hooks (wetdem/protocol.hpp) and steps the
// system in between: the time-step policy, then the integrator; the step
// leading into a check stores the pair forces (System::store_pair_forces),
// the others need not.  The host (io::Run, or a test's in-memory context)
// writes checkpoints, shows the progress line and stops on request.  With a
// step budget the loop returns between two steps and continues later from
// its LoopPosition with the same bits (Python's run.step(n)).
#pragma once
#include <cstdint>
#include <limits>
#include <string>

#include "wetdem/integrator.hpp"
#include "wetdem/protocol.hpp"

namespace wetdem::io {

/// Where a stage's loop stands between two steps; checkpointed with the run.
struct LoopPosition {
  bool check_pending = true;       ///< check at once: the stage begins, or a Checkpoint verdict was given
  std::int64_t continued_at = -1;  ///< step of the last check that said Continue (not repeated on resume)
  bool begun = false;              ///< begin() called, in this process (not checkpointed: a resume begins again)
};

/// What the loop needs of its driver.
class StageHost {
 public:
  virtual ~StageHost() = default;
  virtual RunContext& context() = 0;
  virtual Integrator& integrator() = 0;
  /// A safe point after a check: `level_end` after a Checkpoint verdict (a
  /// checkpoint must be written), else after Continue (progress line and
  /// checkpoint when due).  Stops the run (throws) when asked to.
  virtual void safe_point(const Protocol& p, bool level_end) = 0;
};

/// Runs (or continues, from `pos`) stage `p` until it is done, or until it
/// has made `max_steps` more steps: then it returns when the next thing to do
/// is a step (the checks of the step reached are made), with `pos` ready to
/// continue.  True when the stage is done (end() called, `pos` reset).
bool run_stage(Protocol& p, StageHost& host, LoopPosition& pos,
               std::int64_t max_steps = std::numeric_limits<std::int64_t>::max());

/// "<status> | 1234 steps/s | ETA 4 min 05 s" (the ETA from steps_left at
/// this rate, else from the fraction done in `stage_seconds`).
std::string progress_text(const StageProgress& p, double steps_per_second, double stage_seconds);

}  // namespace wetdem::io
