// wetdem/protocol.hpp — the interface of protocol modules.
//
// A recipe's /protocol is a sequence of stages (preparation, aggregation,
// compression, ...), each a protocol module run on the same System.  The run
// driver owns the loop: it steps the system (time-step policy, integrator),
// writes checkpoints, shows the progress line and its ETA, opens the tables
// and draws the plots, and stops on request.  A protocol is the physics of a
// stage, written as hooks the driver calls:
//
//   begin(ctx)            once, when the stage starts or resumes
//   loop:  done()?        → end
//          check(ctx)     at a check: every check_every() steps counted from
//                         check_origin() (and at once when the stage begins or
//                         after a Checkpoint verdict); Continue, Checkpoint or Done
//          (a step)       the step leading into a check stores the pair forces
//   end(ctx)              once, when done() or check() said so
//
// At a check the state is between two steps: a stage may look at it, write
// table rows and state files, change the cell control.  Between checks the
// driver steps without calling the stage.  A checkpoint may follow any check
// that said Continue (when due, or on a stop request) and always follows one
// that said Checkpoint (e.g. the end of a level), and one may come between two
// checks (a run stepped from Python); a resumed run continues at that point,
// without repeating a Continue check.  A stage must therefore be
// resumable: its progress lives in members that save_state()/load_state()
// round-trip, and begin() re-derives everything else.
//
// A stage declares the tables it writes (tables(), opened by the driver, cut
// back to their checkpointed size on resume) and the plots drawn from them at
// the end of the run (plots()).  A minimal stage, 'relax for n steps':
//
//   class Relax final : public Protocol {
//     long long n_; std::int64_t start_ = -1;
//     std::vector<TableSpec> tables() const override { return {{"relax.csv", {"step", "E_kin"}}}; }
//     void begin(RunContext& ctx) override { if (start_ < 0) start_ = ctx.system().step; }
//     bool done(const System& s) const override { return s.step - start_ >= n_; }
//     long long check_every() const override { return 100; }
//     long long check_origin() const override { return start_; }
//     Verdict check(RunContext& ctx) override {
//       ctx.table("relax.csv").write_row({...}); return Verdict::Continue; }
//     StageProgress progress(const System& s) const override {
//       return {"relax", double(start_ + n_ - s.step)}; }
//     StateRecord save_state() const override { StateRecord r; r.set_integer("start", start_); return r; }
//     void load_state(const StateRecord& r) override { start_ = r.integer("start"); }
//   };
#pragma once
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "wetdem/state_record.hpp"

namespace wetdem {

class System;

/// Reduced units of the run (F0, D_r, V*, κ, P*): defined by the protocols'
/// support code (protocols/support/scales.hpp), not by the kernel.
struct Scales;

/// An append-only text output (CSV) declared by a stage: its size is
/// recorded in every checkpoint and restored on resume, so a resumed run
/// writes exactly what an uninterrupted one would.
class TableOutput {
 public:
  virtual ~TableOutput() = default;
  virtual void write_row(const std::vector<std::string>& cells) = 0;
  virtual const std::filesystem::path& path() const = 0;
};

/// A table a stage writes: DIR/<name> with its header row.
struct TableSpec {
  std::string name;
  std::vector<std::string> header;
  /// With /output/energy_budget, the driver adds the budget's columns
  /// (EnergyBudget::column_names) at the end of the header and its values
  /// after the last step at the end of each row (docs/energy.md).
  bool energy_budget = false;
};

/// One line of a plot: column `y` of the plot's table against its `x`; with a
/// filter_column, only the rows whose field there equals filter_value.  Lines
/// of the same y share a colour; dashed lines have open points.
struct PlotLine {
  std::string y, title, filter_column, filter_value;
  bool dashed = false;
};

/// A PNG drawn by the driver at the end of the run from one of the stage's
/// tables, when the recipe's /output/plots is on (with its gnuplot script
/// beside it).  Best effort: a plot that cannot be drawn is logged, not fatal.
struct PlotDecl {
  std::string file;   ///< "e_vs_logPstar.png", in the output folder
  std::string table;  ///< a table of tables()
  std::string x;      ///< column
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;  ///< log10 axes (rows with a value <= 0 are left out)
  std::vector<PlotLine> lines;
};

/// What the progress line shows of a stage: a status text, and for the ETA
/// the steps still to go (NaN: unknown) or else the fraction done (NaN: no ETA).
struct StageProgress {
  std::string status;
  double steps_left = std::numeric_limits<double>::quiet_NaN();
  double fraction = std::numeric_limits<double>::quiet_NaN();
};

/// What a stage gets from the run.
class RunContext {
 public:
  virtual ~RunContext() = default;
  virtual System& system() = 0;
  virtual const Scales& scales() const = 0;
  /// Seed of this stage, derived from the recipe seed and the stage index.
  virtual std::uint64_t seed() const = 0;
  virtual const std::filesystem::path& output_dir() const = 0;
  /// A table the stage declared (tables()); throws std::logic_error otherwise.
  virtual TableOutput& table(const std::string& name) = 0;
  /// One line in DIR/log.txt and on the terminal.
  virtual void log(const std::string& line) = 0;
  /// Per-level state files (VTK + OVITO) if the recipe asks for them.  In
  /// the ParaView collection DIR/states/states.pvd the states are ordered by
  /// simulated time (each file also records time and step); label_value (a
  /// level index, a step) is not used by the current run driver.
  virtual void write_state(const std::string& stem, double label_value) = 0;
};

class Protocol {
 public:
  /// What a check decides.
  enum class Verdict {
    Continue,    ///< step on
    Checkpoint,  ///< a checkpoint now (a level ended), then check again at once
    Done,        ///< the stage is over (end() follows)
  };

  virtual ~Protocol() = default;
  /// True for preparations that create the grains' positions (and the cell).
  virtual bool creates_configuration() const { return false; }
  /// Checks, before anything runs, that the stage can work with these scales
  /// (e.g. P* needs F0); throws ParamError naming the parameter.
  virtual void validate(const Scales& /*scales*/) const {}
  /// The tables and plots the stage writes (functions of its parameters).
  virtual std::vector<TableSpec> tables() const { return {}; }
  virtual std::vector<PlotDecl> plots() const { return {}; }

  /// Starts the stage, or continues it after load_state().  Throws
  /// SimulationError on failure (as may every hook).
  virtual void begin(RunContext& /*ctx*/) {}
  /// True when nothing is left to do: the driver calls end() without a check
  /// (nor a force evaluation) first.
  virtual bool done(const System& /*s*/) const { return false; }
  /// Steps between checks, and the absolute step they are counted from (read
  /// before every step: they may change at a check).
  virtual long long check_every() const { return 1; }
  virtual long long check_origin() const { return 0; }
  /// A check (see the top of this file); the forces of the state are valid.
  virtual Verdict check(RunContext& ctx) = 0;
  /// Called when the progress line is due, after a check that said Continue.
  virtual StageProgress progress(const System& /*s*/) const { return {}; }
  virtual void end(RunContext& /*ctx*/) {}

  /// The stage's progress for a checkpoint; load_state() gets it back (never
  /// called for a stage that starts afresh).
  virtual StateRecord save_state() const { return {}; }
  virtual void load_state(const StateRecord& /*state*/) {}
};

}  // namespace wetdem
