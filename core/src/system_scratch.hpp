// System::Scratch — one thread's buffers of the force evaluation (private to
// the kernel): the pair pipeline's chunk and batch, the thread's grain sums,
// its part of the neighbour scan, its list of grains shared with other threads.
#pragma once

#include <cstdint>
#include <vector>

#include "pair_pipeline.hpp"
#include "wetdem/system.hpp"

namespace wetdem {

struct System::Scratch : pipeline::ChunkScratch {
  Scratch() {
    ContactBatch& b = batch;
    b.pair = pair; b.i = i; b.j = j;
    b.nx = nx; b.ny = ny; b.nz = nz; b.r = r; b.h = h; b.Rstar = Rstar; b.mstar = mstar; b.inv_mstar = inv_mstar;
    b.dvx = dvx; b.dvy = dvy; b.dvz = dvz; b.hdot = hdot; b.vcx = vcx; b.vcy = vcy; b.vcz = vcz;
    b.wrx = wrx; b.wry = wry; b.wrz = wrz; b.wmx = wmx; b.wmy = wmy; b.wmz = wmz;
    b.fn_elastic = fn_elastic; b.kn = kn; b.k_step = k_step; b.fn = fn; b.ftx = ftx; b.fty = fty; b.ftz = ftz;
    b.mx = mx; b.my = my; b.mz = mz; b.flags = flags;
    for (unsigned t = 0; t < kEnergyTerms; ++t) e_ptr[t] = e_u[t];
  }
  /// A thread's own force and torque sums of the grains (in a team of
  /// threads; sized when the number of grains changes, not per step).
  std::vector<double> sum[6];
  /// The thread's part of the neighbour list's displacement scan (kick-drift pass).
  NeighbourList::Scan scan;
  /// The grains of the thread's range that wait for the other threads' pairs
  /// (gather_forces; capacity kept from step to step).
  std::vector<std::uint32_t> shared;
  /// Sizes the history buffers for the composition (once, not per step).
  void configure(const std::vector<LawSlot>& laws, std::size_t ncol) {
    hist.assign(ncol, pipeline::HistColumn{});
    law_hist.resize(laws.size());
    for (std::size_t l = 0; l < laws.size(); ++l) {
      law_hist[l].clear();
      for (std::size_t c : laws[l].columns) law_hist[l].push_back(hist[c].v);
    }
  }
};

}  // namespace wetdem
