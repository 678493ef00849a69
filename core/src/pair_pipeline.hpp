// The pair pipeline of the force evaluation (private to the kernel; see
// wetdem/system.hpp and wetdem/contact_batch.hpp): the store is cut into
// chunks of kChunk pairs with fixed boundaries; for each chunk the pairs within
// reach are compacted into a ContactBatch, every law of the composition is
// called once on it, and the pair results go back to the store.  System calls
// evaluate_chunk() from its thread team and reduces the chunk results in chunk
// order (system.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wetdem/contact_batch.hpp"
#include "wetdem/system.hpp"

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
  std::uint8_t* state;
  double* const* hist;
  std::size_t ncol, npairs;
  double *Cfx, *Cfy, *Cfz, *Cfn, *Ctix, *Ctiy, *Ctiz, *Ctjx, *Ctjy, *Ctjz;
  // cell and step
  double L0, L1, L2, e0, e1, e2, range, dt;
  bool vector_path;  // System::vector_path and compiled in
};

/// One batch-local history column (contact_batch.hpp: hist[c][k]).
struct alignas(kBatchAlign) HistColumn {
  double v[kChunk];
};

/// Per-thread buffers: one chunk, then one batch.  The batch arrays written
/// by the compaction have 8 spare entries (it stores whole vectors).
constexpr std::size_t kPad = kChunk + 8;
struct ChunkScratch {
  // -- the chunk, by position q in it (reach test) --
  alignas(64) double qdx[kChunk], qdy[kChunk], qdz[kChunk], qr2[kChunk], qRa[kChunk], qRb[kChunk];
  alignas(64) std::uint64_t qin[kChunk];  // chunk pair q is within reach (0 or 1)
  // -- the batch (contact_batch.hpp); Ra, Rb: radii of i and j --
  alignas(64) std::uint32_t pair[kPad], i[kPad], j[kPad];
  alignas(64) double nx[kPad], ny[kPad], nz[kPad], r[kPad], Ra[kPad], Rb[kPad];
  alignas(64) double h[kChunk], Rstar[kChunk], mstar[kChunk], inv_mstar[kChunk];
  alignas(64) double li[kChunk], lj[kChunk], rmin[kChunk];
  alignas(64) double dvx[kChunk], dvy[kChunk], dvz[kChunk], hdot[kChunk], vcx[kChunk], vcy[kChunk], vcz[kChunk];
  alignas(64) double wrx[kChunk], wry[kChunk], wrz[kChunk], wmx[kChunk], wmy[kChunk], wmz[kChunk];
  alignas(64) double fn_elastic[kChunk], kn[kChunk], k_step[kChunk], fn[kChunk], ftx[kChunk], fty[kChunk], ftz[kChunk];
  alignas(64) double mx[kChunk], my[kChunk], mz[kChunk];
  alignas(64) std::uint64_t flags[kChunk];
  // -- pair results --
  alignas(64) double Fx[kChunk], Fy[kChunk], Fz[kChunk], tix[kChunk], tiy[kChunk], tiz[kChunk];
  alignas(64) double tjx[kChunk], tjy[kChunk], tjz[kChunk], bx[kChunk], by[kChunk], bz[kChunk], ov[kChunk];
  // -- batch-local history: column c of the store is hist[c]; law l sees law_hist[l] --
  std::vector<HistColumn> hist;
  std::vector<std::vector<double*>> law_hist;
  ContactBatch batch;
};

/// Reach, batch, laws and results of chunk `chunk` of the store.
void evaluate_chunk(const Kernel& K, const std::vector<LawSlot>& laws, ChunkScratch& cs, std::size_t chunk,
                    detail::ChunkResult& out);

/// Whether the AVX-512 phases were compiled in (the build machine has AVX-512).
bool vector_path_compiled();

}  // namespace wetdem::pipeline
