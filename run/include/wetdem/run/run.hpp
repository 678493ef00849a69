// wetdem/run/run.hpp — how a recipe becomes a run.
//
//   Recipe ──build_system()──▶ System (grains, cell, laws, neighbour list)
//          ──Run::execute()──▶ each protocol stage in turn (run_stage(), stage_loop.hpp)
// The output folder holds run.json (the resolved recipe, itself a valid
// recipe, plus the wetdem version, git revision and the files the stages
// declared), log.txt, the stages' tables, plots and state files, and
// checkpoint.bin.  `wetdem run --resume DIR`
// rebuilds the run from DIR/run.json and continues from the checkpoint; the
// tables are cut back to their size at the checkpoint, so the resumed run
// writes exactly what an uninterrupted one would.
#pragma once
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wetdem/integrator.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/run/recipe.hpp"
#include "wetdem/run/stage_loop.hpp"
#include "wetdem/protocol.hpp"
#include "wetdem/system.hpp"
#include "support/scales.hpp"

namespace wetdem::io {

/// Builds the System of a recipe: grains (radii drawn from the seed, or read
/// from /particles/file), cell, composition, neighbour skin, time-step policy.
void build_system(const Recipe& r, System& s, int threads);

/// What the checks need of the grains: exact from built grains, or from the
/// recipe alone (grains drawn from a distribution: its expected values, and
/// for r_max the smallest radius the largest grain can have).
struct GrainSummary {
  double count = 0;
  double mean_d = 0;  ///< m
  double volume = 0;  ///< total grain volume (m³)
  double r_max = 0;   ///< m
};
GrainSummary summarize(const Particles& p);
/// Without drawing the grains (time independent of /particles/count);
/// refuses a lognormal distribution with (almost) no weight in [min, max].
GrainSummary summarize(const Recipe& r);

/// Reference scales of a recipe and its grains (docs/MODEL.md §1).
Scales make_scales(const Recipe& r, const GrainSummary& g);
Scales make_scales(const Recipe& r, const System& s);
/// Asks every protocol stage whether it can work with these scales
/// (Protocol::validate); a refusal becomes a RecipeError at
/// /protocol/<k>/<parameter>.
void validate_stages(const Recipe& r, const Scales& sc);
/// Everything Run refuses before it starts, by key: grain mass and scales
/// that overflow, a first cell smaller than twice the neighbour cut-off,
/// then validate_stages().  `wetdem check` and Run both call it.
void validate_recipe(const Recipe& r, const GrainSummary& g, const Scales& sc);
/// `wetdem check`: validate_recipe() without drawing the grains (a
/// /particles/file is read).
void check_recipe(const Recipe& r);

/// Thrown at a safe point after the final checkpoint when the user asked the
/// run to stop (SIGINT/SIGTERM).
struct StopRequested {};

class Run final : public RunContext, private StageHost {
 public:
  struct Options {
    std::filesystem::path out;
    int threads = 1;
    bool overwrite = false;  ///< accept a non-empty output folder
    bool quiet = false;      ///< no progress line
    std::string command;     ///< command line, recorded in run.json
    /// Embedding (the Python module): every row a protocol writes to a
    /// table, after it is written, with the table's name and header.
    std::function<void(const std::string&, const std::vector<std::string>&, const std::vector<std::string>&)> on_row;
    /// Embedding: log and progress lines (progress true) go here instead of
    /// the terminal; log.txt is written either way.
    std::function<void(const std::string&, bool)> on_log;
  };
  /// A new run into opt.out (refused if not empty, unless opt.overwrite).
  Run(Recipe recipe, Options opt);
  /// Continues the run in `dir` from its checkpoint (or from the start).
  static std::unique_ptr<Run> resume(const std::filesystem::path& dir, Options opt);
  ~Run() override;

  /// Runs the remaining stages.  Returns 0 when finished, 3 when stopped on
  /// request after a checkpoint.  Throws SimulationError on failure.
  int execute();
  /// Embedding (Python's run.step(n)): `n` more steps, through the stages,
  /// fewer only at the end of the run; returns when the next thing to do is a
  /// step (the checks of the step reached made).  0, or 3 as execute().
  int step(std::int64_t n);
  /// Embedding: to the end of the current stage; the next call starts the next.
  int stage();
  /// Every stage has ended.
  bool done() const { return stage_ >= recipe_.protocol_objects.size(); }
  /// The current stage (the number of stages when done).
  std::size_t stage_index() const { return stage_; }
  /// Its progress line's contents; empty when it has not begun.
  std::optional<StageProgress> progress() const;
  /// Forgets a stop request once answered (status 3), so the run can go on.
  void clear_stop_request();

  // RunContext
  System& system() override { return system_; }
  const Scales& scales() const override { return scales_; }
  std::uint64_t seed() const override;
  const std::filesystem::path& output_dir() const override { return dir_; }
  TableOutput& table(const std::string& name) override;
  void log(const std::string& line) override;
  void write_state(const std::string& stem, double label_value) override;

  bool stop_requested() const;

  const Recipe& recipe() const { return recipe_; }
  /// Writes a checkpoint now.
  void write_checkpoint();

 private:
  struct StopSignals;
  /// `lock` non-null: resuming the folder it holds.
  Run(Recipe recipe, Options opt, std::unique_ptr<FolderLock> lock);
  // StageHost
  RunContext& context() override { return *this; }
  Integrator& integrator() override { return *integrator_; }
  void safe_point(const Protocol& p, bool level_end) override;

  /// Runs until `stop_at` (a step) is reached or, with one_stage, the
  /// current stage ends, or the run ends.
  int advance(std::int64_t stop_at, bool one_stage);
  void start_stage(Protocol& p);
  void open_tables(const Protocol& p);
  void draw_plots();
  void show_progress(const std::string& line);
  /// The files the stages declare (tables, plots and their scripts).
  std::vector<std::string> declared_outputs() const;
  void write_run_json();
  void load_checkpoint();
  void remove_previous_run();

  std::unique_ptr<StopSignals> signals_;  // SIGINT/SIGTERM ask for a checkpoint and a stop
  std::unique_ptr<FolderLock> lock_;      // one writer per run folder
  Recipe recipe_;
  Options opt_;
  std::filesystem::path dir_;
  System system_;
  std::unique_ptr<Integrator> integrator_;
  Scales scales_;
  std::size_t stage_ = 0;
  std::vector<std::optional<StateRecord>> stage_state_;  // restored states, consumed when a stage starts
  std::map<std::string, std::unique_ptr<TableOutput>> tables_;
  std::map<std::string, std::uintmax_t> resumed_sizes_;
  LoopPosition loop_;  // of the current stage
  std::chrono::steady_clock::time_point stage_wall_start_;
  std::int64_t stage_first_step_ = 0;  // in this process
  std::string folder_identity_;  // recipe_identity() of run.json as read on resume
  std::ofstream log_;
  std::chrono::steady_clock::time_point last_checkpoint_, last_progress_;
  bool progress_shown_ = false;
  bool finished_ = false;  // the end of the run handled (final checkpoint, plots), in this process
};

}  // namespace wetdem::io
