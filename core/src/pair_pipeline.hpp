// The pair pipeline of the force evaluation (private to the kernel; see
// wetdem/system.hpp and wetdem/contact_batch.hpp): the store is cut into
// chunks of kChunk pairs with fixed boundaries; for each chunk the pairs within
// reach are compacted into a ContactBatch, every law of the composition is
// called once on it, and the pair results go back to the store.  System calls
// evaluate_chunk() from its thread team and reduces the chunk results in chunk
// order (force_evaluation.cpp).
#pragma once

#include <cstddef>
#include <array>
#include <cstdint>
#include <vector>

#include "wetdem/contact_batch.hpp"
#include "wetdem/system.hpp"

namespace wetdem {
namespace detail {
/// What the force loop keeps of one chunk of the store for the energy
/// budget: per law l, its work over the step and its stored energy, of its
/// normal force at 2l, of the rest (tangential force and moments) at 2l + 1.
struct EnergyChunk {
  std::vector<double> W, U;
  std::array<double, kEnergyTerms> Ut{};
};
/// What the force loop keeps of one chunk of the store.
struct ChunkResult {
  Sym3 virial{};
  InteractionCounts counts{};
  double kmax = 0.0, omax = 0.0;
  std::uint32_t opair = 0;
};
}  // namespace detail
}  // namespace wetdem

namespace wetdem::pipeline {

/// Pairs of the store per chunk.  Chunk boundaries are fixed (independent of
/// the thread count), which makes the chunk reductions deterministic.
inline constexpr std::size_t kChunk = 128;
static_assert(kChunk <= kMaxBatch, "a chunk must fit in one batch");

/// Raw pointers and constants of one force evaluation (set once per call of
/// compute_forces; the phases read them through a const reference).
struct Kernel {
  // grains
  const double *sx, *sy, *sz, *rad, *mass, *vx, *vy, *vz, *wx, *wy, *wz;
  // store: identity, state, history, results
  const std::uint32_t *ci, *cj;
  const std::int8_t *shx, *shy, *shz;
  const std::uint32_t* first_pair;  // per grain: its first pair (by index), or kStoreAll
  std::uint8_t* state;
  double* const* hist;
  std::size_t ncol, npairs;
  double *Cfx, *Cfy, *Cfz, *Cfn, *Ctix, *Ctiy, *Ctiz, *Ctjx, *Ctjy, *Ctjz;
  // vector path: grain g's sx, sy, sz, R at pos[4g ...] (32-byte aligned) and
  // vx, vy, vz, wx, wy, wz, m, 0 at kin[8g ...] (64-byte aligned), packed
  // from the arrays above at the start of the evaluation (pack_grains)
  const double *pos, *kin;
  // cell and step
  double L0, L1, L2, e0, e1, e2, range, dt;
  bool vector_path;  // System::vector_path and compiled in
  // vector path: prefetch the j grains' packed copies ahead (prefetch_partners):
  // in a team (many are in the other core's cache) or when the copies exceed
  // what one core's L2 holds
  bool prefetch;
  // energy budget: the first of its store columns (kEnergyColumns per law), or kNoEnergy;
  // whether this evaluation ends an integrator step (its work is accounted)
  std::size_t energy_col;
  bool energy_step;
};

/// Kernel::energy_col when the budget is off.
inline constexpr std::size_t kNoEnergy = ~std::size_t(0);
/// Store columns of the energy budget per law: its last normal force on j,
/// tangential force on j, and the sum and the difference of its torques on i
/// and j (System::set_laws).
inline constexpr std::size_t kEnergyColumns = 12;

/// Per-thread buffers: one chunk, then one batch.  The batch arrays written
/// by the compaction, and those the vector path reads whole vectors of, have
/// 8 spare entries.
constexpr std::size_t kPad = kChunk + 8;

/// One batch-local history column (contact_batch.hpp: hist[c][k]).
struct alignas(kBatchAlign) HistColumn {
  double v[kPad];
};
struct ChunkScratch {
  // -- the chunk, by position q in it (reach test) --
  alignas(64) double qdx[kChunk], qdy[kChunk], qdz[kChunk], qr2[kChunk], qRa[kChunk], qRb[kChunk];
  alignas(64) std::uint64_t qin[kChunk];  // chunk pair q is within reach (0 or 1)
  std::uint8_t kmask[kChunk / 8];          // vector path: pairs 8b..8b+7 of the chunk within reach (bits)
  // -- the batch (contact_batch.hpp); Ra, Rb: radii of i and j --
  alignas(64) std::uint32_t pair[kPad], i[kPad], j[kPad];
  alignas(64) double nx[kPad], ny[kPad], nz[kPad], r[kPad], Ra[kPad], Rb[kPad];
  alignas(64) double h[kChunk], Rstar[kChunk], mstar[kChunk], inv_mstar[kChunk];
  alignas(64) double li[kChunk], lj[kChunk], rmin[kChunk];
  alignas(64) double dvx[kChunk], dvy[kChunk], dvz[kChunk], hdot[kChunk], vcx[kChunk], vcy[kChunk], vcz[kChunk];
  alignas(64) double wrx[kChunk], wry[kChunk], wrz[kChunk], wmx[kChunk], wmy[kChunk], wmz[kChunk];
  alignas(64) double fn_elastic[kChunk], kn[kChunk], k_step[kChunk], fn[kPad], ftx[kChunk], fty[kChunk], ftz[kChunk];
  alignas(64) double mx[kChunk], my[kChunk], mz[kChunk];
  alignas(64) std::uint64_t flags[kPad];
  // -- pair results --
  alignas(64) double Fx[kPad], Fy[kPad], Fz[kPad], tix[kPad], tiy[kPad], tiz[kPad];
  alignas(64) double tjx[kPad], tjy[kPad], tjz[kPad], bx[kChunk], by[kChunk], bz[kChunk], ov[kChunk];
  // -- batch-local history: column c of the store is hist[c]; law l sees law_hist[l] --
  std::vector<HistColumn> hist;
  std::vector<std::vector<double*>> law_hist;
  ContactBatch batch;
  // -- energy budget (used only when it is on) --
  alignas(64) double e_u[kEnergyTerms][kChunk];  // ContactBatch::energy
  double* e_ptr[kEnergyTerms];
  alignas(64) double e_before[7][kChunk];        // fn, ft, m before a law
  detail::EnergyChunk* e_out = nullptr;          // the chunk's sums (evaluate_chunk)
};

/// Packed copies of the grains' positions and kinematics (Kernel::pos, kin).
struct alignas(32) PackedPos {
  double v[4];
};
struct alignas(64) PackedKin {
  double v[8];
};

/// Grains [g0, g1) into the packed copies.
void pack_grains(const Particles& P, PackedPos* pos, PackedKin* kin, std::size_t g0, std::size_t g1);

/// Force and torque sums of the grains, one thread's (virial_and_sums).
struct GrainSums {
  double *fx, *fy, *fz, *tx, *ty, *tz;
};

/// store_before of evaluate_chunk: every pair.
inline constexpr std::uint32_t kStoreAll = 0xffffffffu;

/// Reach, batch, laws and results of chunk `chunk` of the store.  The pair
/// results are added to `sums`, pair by pair in pair order (each thread runs
/// its chunks in chunk order: its sums are left folds in pair order,
/// System::evaluate).  They also go into the store for the pairs that name a
/// grain whose first pair is before `store_before` (kStoreAll: every pair; 0:
/// none), the pairs out of reach with zeros; the portable path stores every
/// pair when store_before > 0.  With the energy budget on (Kernel::energy_col),
/// `energy` gets each law's work and stored energy over the chunk.
void evaluate_chunk(const Kernel& K, const std::vector<LawSlot>& laws, ChunkScratch& cs, std::size_t chunk,
                    detail::ChunkResult& out, const GrainSums& sums, std::uint32_t store_before,
                    detail::EnergyChunk* energy = nullptr);

/// Whether the AVX-512 phases were compiled in (the build machine has AVX-512).
bool vector_path_compiled();

}  // namespace wetdem::pipeline
