// System::Impl — the system's private state (wetdem/system.hpp): the
// composition, the force evaluation's thread buffers, shares, chunk results,
// packed grains and pair indices, and the last evaluation's results.
// Private to the kernel: a change here changes no module's ABI.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "pair_pipeline.hpp"
#include "system_scratch.hpp"
#include "wetdem/system.hpp"

namespace wetdem {

struct System::Impl {
  std::vector<LawSlot> laws_;
  std::vector<double*> hist_cols_;              // the store's history columns
  long laws_generation_ = 0;                    // bumped by set_laws
  long scratch_config_ = -1;                    // laws_generation_ the scratch buffers are sized for
  std::vector<bool> column_odd_;                // per store column: odd under i <-> j
  std::vector<std::unique_ptr<Scratch>> scratch_;
  std::vector<detail::ChunkResult> chunks_;      // per chunk of the store, combined in chunk order
  std::vector<std::size_t> share_begin_;         // first chunk of each thread's share (evaluate)
  std::vector<double> chunk_rate_;                // per thread: chunks per second (smoothed)
  std::vector<double> chunk_seconds_;             // per thread: time in its chunks, this evaluation
  std::vector<pipeline::PackedPos> packed_pos_;  // the grains packed for the vector path (pair_pipeline.hpp)
  std::vector<pipeline::PackedKin> packed_kin_;
  // transposed index (pairs where a grain is j) and CSR of the pairs by i, for the continued sums
  std::vector<std::uint32_t> by_j_start_, by_j_pair_, by_i_start_;
  // per grain: its first pair ([0, n), evaluate's store selection), then its
  // last pair ([n, 2n), the gather's test of a grain's pairs against a share);
  // kStoreAll and 0 for a grain without pairs
  std::vector<std::uint32_t> pair_ends_;
  Sym3 virial_{};
  InteractionCounts counts_{};
  double max_k_over_m_ = 0.0;
  // -- energy budget (energy.cpp) --
  bool energy_on_ = false;
  bool stepping_ = false;       // the evaluation is an integrator's step (compute_forces(StepHooks&))
  std::size_t energy_col_ = 0;  // the first of its store columns
  std::vector<detail::EnergyChunk> energy_chunks_;  // per chunk, combined in chunk order
  EnergyBudget energy;
};

}  // namespace wetdem
