// wetdem/system.hpp — the simulated system and its force evaluation.
//
// System = grains + periodic cell + contact store + the composition of contact
// laws + neighbour list.  compute_forces() is the only place where laws run:
//   1. neighbour maintenance (rebuild when the criterion of neighbour.hpp says
//      so; with an integrator's hooks, compute_forces(StepHooks&), the
//      criterion is checked after the thread team's first pass over the
//      grains, which also runs the hooks' before_forces and packs them);
//   2. for each fixed chunk of the store: the pairs within reach are gathered
//      into a ContactBatch, every law is called once on it, and the resulting
//      pair forces and torques are added to the grains' sums, pair by pair in
//      the order of the store (and written into the store when asked for:
//      store_pair_forces); each chunk makes its virial;
//   3. with several threads, each sums its share of the chunks and the
//      grains shared between shares continue the sum of the first (from the
//      pair forces the later threads leave in the store), so every grain's
//      force is the same fold in pair order and the result is bitwise the
//      same for any number of threads; chunk virials are summed in chunk order.
//      Each thread's grain loops take the grains of its chunks (grain_share);
//   4. with hooks, each grain is handed to after_forces as soon as its force
//      is summed (step_hooks.hpp).
// The kernel knows no specific law and no protocol.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "wetdem/cell.hpp"
#include "wetdem/contact_law.hpp"
#include "wetdem/contact_store.hpp"
#include "wetdem/energy.hpp"
#include "wetdem/neighbour.hpp"
#include "wetdem/particles.hpp"

namespace wetdem {

class StepHooks;

/// A run-time failure of the simulation (blow-up, impossible geometry): the
/// CLI exits with status 1 and keeps what was written.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Symmetric 3×3 tensor stored as xx, yy, zz, yz, xz, xy.
using Sym3 = std::array<double, 6>;

/// A law of the composition, with the name it was loaded under.
struct LawSlot {
  std::string name;                         ///< module name, e.g. "hertz"
  std::shared_ptr<const ContactLaw> law;
  std::vector<std::size_t> columns;         ///< its history columns in the store
};

/// Statistics of the interactions at the last force evaluation.
struct InteractionCounts {
  std::size_t touching = 0;  ///< pairs with h > 0
  std::size_t distant = 0;   ///< pairs with h <= 0 held by an interaction at D > 0 (zd)
  std::size_t sliding = 0;   ///< contacts on the Coulomb cone
  std::size_t in_range = 0;  ///< pairs evaluated
};

/// How the time step is chosen (recipe /time_step).
///
/// Automatic (dt = 0): the estimate is fraction · min over the pairs within
/// reach of sqrt(m*/max(k_N, k_step)), where k_step is the stiffness a
/// closing pair will reach in its collision (contact_batch.hpp), bounded by
/// dt_max and so that no pair closes by more than half the distance within
/// which pairs are evaluated.  Velocity Verlet conserves energy only at a
/// step that does not follow the state (tests/test_time_step.cpp), so dt
/// goes down at once when the estimate falls below it (to kDtMargin below
/// the estimate), but up only at every kDtRiseInterval-th step, by kDtGrowth
/// at most, when the estimate exceeds it by kDtRaise; and the estimate of a
/// contact holds through its collision (a normal law gives an opening
/// contact, too, the stiffness at the peak of its collision).
/// Pairs that may touch within the next step are evaluated
/// (System::compute_forces), so a normal law sees a collision coming even
/// when no law has a range (dry grains).
struct TimeStepPolicy {
  double dt = 0.0;        ///< > 0: fixed time step (s)
  double fraction = 0.1;  ///< auto: the fraction of sqrt(m*/k) above ...
  double dt_max = 0.0;    ///< ... bounded by dt_max (s), which is also used without contacts
  /// Largest growth of the automatic dt from one step to the next.
  static constexpr double kDtGrowth = 1.25;
  /// dt is raised only when the estimate exceeds it by more than this factor.
  static constexpr double kDtRaise = 1.1;
  /// ... and only at the steps that are multiples of this.
  static constexpr long kDtRiseInterval = 1000;
  /// A decrease goes this factor below the estimate, so that the estimate's
  /// creep through a collision (the peak a closing pair will reach, from
  /// its current approach) does not change dt at every step of it.
  static constexpr double kDtMargin = 1.05;
};

/// Checks that a composition can work: each exclusive role (normal,
/// tangential, rolling) filled at most once, every law's needs provided by a
/// law before it.  Throws std::invalid_argument naming the laws.
void check_composition(const std::vector<LawSlot>& laws);
/// Checks that `b` can take the place of law `a` (named `name`) during a run
/// (System::replace_law): same roles, shared quantities, history columns and
/// scales.  Throws std::invalid_argument naming what differs.
void check_law_replacement(const std::string& name, const ContactLaw& a, const ContactLaw& b);

/// The module-facing view of the system.  Its public members are the stable
/// contract with modules (protocols, integrators): the state arrays
/// (particles), the cell and its control (cell, kick_cell/drift_cell of
/// integrator.hpp), the contact store (contacts: read, and the per-pair
/// forces when store_pair_forces), the neighbour list, time and step, the
/// settings below, the force evaluation (compute_forces, with or without an
/// integrator's hooks) and the observables.  Their layout and signatures are
/// part of the ABI (abi.hpp).  Everything else (the composition's buffers,
/// thread scratch, packed grains, chunk results, pair indices, the last
/// evaluation's results) is in Impl, private to the kernel
/// (core/src/system_impl.hpp): changing it changes no module's ABI.
class System {
 public:
  System();
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  Particles particles;
  Cell cell;
  ContactStore contacts;
  NeighbourList neighbours;

  double dt = 0.0;    ///< current time step (s)
  double time = 0.0;  ///< simulated time (s)
  long step = 0;      ///< steps done

  TimeStepPolicy time_step;
  /// Sets dt from the policy and the stiffest contact of the last force
  /// evaluation (called by the run before every step).
  void update_time_step();

  /// A step stops with SimulationError when a deflection exceeds this
  /// fraction of the smaller radius.
  double max_overlap_fraction = 0.25;
  /// Number of threads for the force loop (1 = serial).
  int threads = 1;
  /// Use the AVX-512 reach test and geometry when the build has them
  /// (vector_path_compiled()); false runs the portable phases, which give
  /// bitwise the same forces (tests/test_determinism.cpp compares them).
  bool vector_path = true;
  static bool vector_path_compiled();
  /// Whether the next force evaluations write each pair's force and torques
  /// into the store (ContactStore::fx ... tjz, fn).  The grains' sums, the
  /// virial, the counts and the pair flags (ContactStore::state) are made
  /// either way; the per-pair forces are only for looking at (state files,
  /// checkpoints, user code), and writing them costs a third of a step on
  /// one thread (docs/performance.md).  With false, the store's per-pair
  /// forces are unspecified until an evaluation made with true.  Protocols
  /// set it false on the steps after which they do not look (compress,
  /// aggregate: true on the step before each equilibrium check).
  bool store_pair_forces = true;
  /// On the steps not looked at, the threads after the first store only the
  /// pairs the gather reads back (those of the grains shared with an earlier
  /// thread) when the store's pair forces exceed this many bytes, all their
  /// pairs below (faster while they fit in a cache: bench_step at N = 4000,
  /// 1.5 MB, two threads: 10 % faster storing all; N = 32000, 12 MB: 7 %
  /// faster selecting).  A speed setting: no bit depends on it.
  std::size_t select_store_bytes = std::size_t(4) << 20;
  /// Grains are renumbered in spatial (cell-list) order every this many
  /// neighbour rebuilds, for cache locality (0 = never).  Stable ids are kept
  /// in Particles::id; indices are not stable across steps.
  int sort_interval = 20;
  /// Rebuild count at the last spatial sort (checkpointed).
  long last_sort = -1000000;

  /// Sets the composition (laws in recipe order).  Checks it (exclusive roles,
  /// needs before provides) and declares the history columns; throws
  /// std::invalid_argument naming the laws when it cannot work.  Must be
  /// called before the first force evaluation.
  void set_laws(std::vector<LawSlot> laws);
  const std::vector<LawSlot>& laws() const;
  /// Replaces law k of the composition by another object of the same law
  /// (other parameters, e.g. a stage's), keeping the contact store and every
  /// pair's history: the stored forces stay those of the last evaluation and
  /// the new parameters act from the next one.  Throws what
  /// check_law_replacement throws (the run's reduced units rest on the
  /// scales).  A change of range() updates the neighbour list's range.
  void replace_law(std::size_t k, std::shared_ptr<const ContactLaw> law);
  /// Largest range of the composition (m).
  double interaction_range() const;

  /// Neighbour skin (m).  Invalidates the list.
  void set_skin(double skin);

  /// Evaluates all forces and torques at the current state (see file comment).
  /// Incremental laws advance their history by one step each call, so an
  /// integrator calls it once per step; forces_valid says whether the stored
  /// forces belong to the current state (false after a set-up change).
  void compute_forces();
  /// compute_forces() with an integrator's hooks (wetdem/step_hooks.hpp):
  /// before_pass, each grain's before_forces, the forces, each grain's
  /// after_forces as soon as its force is summed, after_pass.  One thread
  /// team and one pass over the grains on each side of the forces; the same
  /// bits as the hooks and compute_forces() one after the other.
  void compute_forces(StepHooks& hooks);
  bool forces_valid = false;
  /// Forces a neighbour rebuild at the next force evaluation.
  void invalidate_neighbours() { neighbours.valid = false; }

  // -- results of the last force evaluation --
  /// Σ_{i<j} F_ij ⊗ r_ij (N m), symmetric part (F_ij: force by i on j, r_ij = r_j − r_i).
  const Sym3& virial() const;
  const InteractionCounts& counts() const;
  /// max over the pairs evaluated of max(kn (in contact), k_step)/m* (1/s²);
  /// 0 when there is no contact and no closing pair.
  double max_stiffness_over_mass() const;
  /// Bound on the closing speed of any pair in the current state:
  /// 2 max_i |v'_i| + max_α |ε̇_α| (2 R_max + range + skin) (m/s).
  double closing_speed_bound() const;

  // -- derived quantities (deterministic reductions) --
  /// Σ_i m_i v'_i ⊗ v'_i (kg m²/s²).
  Sym3 kinetic_tensor() const;
  /// Stress tensor, eq. 4 (compression positive): (kinetic + virial)/Ω.
  Sym3 stress() const;
  /// Translational + rotational kinetic energy of the fluctuations (J).
  double kinetic_energy() const;
  double max_force() const;   ///< max_i |F_i| (N)
  double max_torque() const;  ///< max_i |T_i| (N m)
  double total_mass() const;
  /// Solid volume Σ 4/3 π R³ over the cell volume.
  double solid_fraction() const;
  /// Real position of grain k, wrapped in [0, L).
  std::array<double, 3> position(std::size_t k) const;

  /// Interactions (contacts and distant menisci) per grain, from the last evaluation.
  std::vector<int> coordination() const;

  // -- energy budget (wetdem/energy.hpp, docs/energy.md) --
  /// Turns the budget on or off.  Declares (or removes) the kernel's per-pair
  /// columns of it (each law's last force and torques), which resets the
  /// contact store: call it after set_laws, before the first force evaluation.
  void set_energy_budget(bool on);
  bool energy_budget() const;
  /// The budget after the last step; valid after the first evaluation with it on.
  const EnergyBudget& energy() const;
  /// Starts the budget's sums from the current state (W_ext, D = 0, E_start =
  /// K + U now); protocols call it where a table's budget starts.
  void reset_energy_budget();

  // -- checkpoint support --
  /// Restores the energy budget saved with the state (EnergyBudget::save);
  /// throws std::invalid_argument on a vector of the wrong size.
  void restore_energy(const std::vector<double>& saved);
  /// Restores the results of the force evaluation saved with the state.
  void restore_results(const Sym3& virial, const InteractionCounts& counts, double max_k_over_m);
  /// Rebuilds the derived per-grain pair indices after the store was loaded.
  void rebuild_pair_indices();

 private:
  struct Scratch;
  /// The evaluation; with before, h's before_forces runs in its first pass.
  void evaluate(StepHooks* h, bool before);
  /// The neighbour list checked and, when needed, rebuilt (with the spatial sort).
  void maintain_neighbours(StepHooks* h);
  void gather_forces(StepHooks* h, int team, int t, bool settled);
  void spatial_sort(StepHooks* h);
  /// The grains of thread t of a team of `team` whose share is the chunks
  /// [c0, c1): from the first i of its share (0 for the first thread) to the
  /// first i of the next (every grain after it for the last thread).
  std::pair<std::size_t, std::size_t> grains_of_chunks(std::size_t c0, std::size_t c1, int t, int team) const;
  /// The grains [first, second) that thread t of a team of `team` updates in
  /// the grain loops of an evaluation (the kick-drift pass, the packing, the
  /// gather): those whose pairs it evaluates (grains_of_chunks of its share,
  /// in share_begin_), so that a grain's data stays in one core's cache from one
  /// phase to the next; equal ranges when the shares are of another team
  /// size.  Contiguous, in order, covering every grain.  A speed matter:
  /// each grain gets the same arithmetic on any thread.
  std::pair<std::size_t, std::size_t> grain_share(int t, int team) const;
  /// Gap (m) below which pairs are evaluated besides the laws' range: those
  /// that may touch within the next step (TimeStepPolicy).
  double closing_band() const;
  /// Range the neighbour list covers: the laws' range, and under the
  /// automatic time step at least skin/4 (the largest closing band).
  double list_range() const;
  /// The chunks' energy sums into the budget (energy.cpp); `step`: the
  /// evaluation is an integrator's step, whose work and dissipation count.
  void collect_energy(bool step);
  /// The end of a step for the budget: kinetic energies, the external work
  /// and the cell's dissipation over the step (energy.cpp).
  void account_energy_step();

  struct Impl;  // the private state: core/src/system_impl.hpp
  std::unique_ptr<Impl> impl_;
};

}  // namespace wetdem
