// The force evaluation (System::evaluate, wetdem/system.hpp): the thread team,
// its shares of the contact store's chunks, the integrator's grain hooks
// (step_hooks.hpp), the gather of each grain's force in pair order, and the
// reductions over the chunks.  The
// pair pipeline each thread runs on its chunks is pair_pipeline.cpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "pair_pipeline.hpp"
#include "system_impl.hpp"
#include "wetdem/step_hooks.hpp"
#include "wetdem/system.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

using pipeline::kChunk;
using pipeline::Kernel;

namespace {

/// Start of part u of [0, total) cut into `team` contiguous parts in
/// proportion to the weights w[0 .. team).
std::size_t split(std::size_t total, const std::vector<double>& w, int team, int u) {
  if (u <= 0) return 0;
  if (u >= team) return total;
  // prefix sums in one fixed order: below(u) never decreases with u, nor
  // does the rounded result, so the parts never overlap
  double below = 0.0, all = 0.0;
  for (int v = 0; v < team; ++v) {
    if (v == u) below = all;
    all += w[static_cast<std::size_t>(v)];
  }
  return std::min(total, static_cast<std::size_t>(static_cast<double>(total) * (below / all) + 0.5));
}

/// Grains per block of the first pass and of the gather (their arrays stay
/// in L1 from one loop of the block to the next).
constexpr std::size_t kGrainBlock = 256;

/// One thread prefetches the partners' packed copies (pipeline::Kernel::
/// prefetch) when these are larger than this (N ≈ 11 000): below, they stay
/// in its L2 from step to step, and the prefetches cost 3 % of the step.
constexpr std::size_t kPrefetchBytes = std::size_t(1) << 20;

/// The work rate of a thread, smoothed over the steps (the weights of split()).
void update_rate(double& rate, double units, double seconds) {
  if (!(units > 0.0 && seconds > 0.0)) return;
  const double r = units / seconds;
  rate = rate > 0.0 ? 0.9 * rate + 0.1 * r : r;
}

}  // namespace

void System::gather_forces(StepHooks* h, int team, int t, bool settled) {
  Impl& I = *impl_;
  // Grain g's force is the left fold, from +0, of its pairs' contributions in
  // pair order (+F where g is j, −F where g is i; torques t_j, t_i).  The
  // store is sorted by (i, j) with i < j, so that order is: every pair where g
  // is j, then every pair where g is i.  Thread t's sums hold that fold over
  // the pairs of its share (evaluate); here each grain takes the sum of the
  // thread of its first pair and, if its last pair belongs to a later
  // thread, continues it with its pairs from the end of that share on, read
  // back from the store.  Pairs out of reach hold exact zeros there: from +0
  // a sum of doubles never becomes −0, so adding +0 changes no bit.  With
  // hooks h, the grains whose forces are final are then handed to
  // h->after_forces, a block or a list at a time.
  //
  // Each thread of evaluate()'s team calls it twice.  Before the barrier that
  // ends the chunks (settled = false): the grains of its range (grain_share)
  // whose pairs are all its own, which it finishes, listing the others.
  // After that barrier (settled): its part of all the threads' lists, which
  // are shared out in equal parts.  One thread: orphaned worksharing without
  // a barrier (nowait), in a region that ends with one (or serially).
  Particles& P = particles;
  const long n = static_cast<long>(P.size());
  if (team <= 1) {  // one thread made every sum: the hook alone
    if (h != nullptr && !settled) h->after_forces(P, 0, P.size());
    return;
  }
  const ContactStore& C = contacts;
  const std::uint32_t* __restrict jstart = I.by_j_start_.data();
  const std::uint32_t* __restrict jpair = I.by_j_pair_.data();
  const std::uint32_t* __restrict istart = I.by_i_start_.data();
  const double* __restrict Cfx = C.fx.data();
  const double* __restrict Cfy = C.fy.data();
  const double* __restrict Cfz = C.fz.data();
  const double* __restrict Ctix = C.tix.data();
  const double* __restrict Ctiy = C.tiy.data();
  const double* __restrict Ctiz = C.tiz.data();
  const double* __restrict Ctjx = C.tjx.data();
  const double* __restrict Ctjy = C.tjy.data();
  const double* __restrict Ctjz = C.tjz.data();
  double* __restrict Pfx = P.fx.data();
  double* __restrict Pfy = P.fy.data();
  double* __restrict Pfz = P.fz.data();
  double* __restrict Ptx = P.tx.data();
  double* __restrict Pty = P.ty.data();
  double* __restrict Ptz = P.tz.data();
  const std::size_t* share = I.share_begin_.data();
  auto thread_of = [&](std::uint32_t p) {  // the share that holds pair p
    const std::size_t c = p / kChunk;
    int u = 0;
    while (u + 1 < team && c >= share[u + 1]) ++u;
    return u;
  };
  // the threads of grain g's first and last pairs (-1 without pairs)
  const std::uint32_t* __restrict first_pair = I.pair_ends_.data();
  const std::uint32_t* __restrict last_pair = first_pair + n;
  auto threads_of = [&](long g, int& first, int& last) {
    if (first_pair[g] == pipeline::kStoreAll) {
      first = last = -1;
      return;
    }
    first = thread_of(first_pair[g]);
    last = thread_of(last_pair[g]);
  };
  auto finish = [&](long g, int first, int last) __attribute__((always_inline)) {
    if (first < 0) {  // no pair: zero force
      Pfx[g] = Pfy[g] = Pfz[g] = Ptx[g] = Pty[g] = Ptz[g] = 0.0;
      return;
    }
    const Scratch& o = *I.scratch_[static_cast<std::size_t>(first)];
    double fx = o.sum[0][g], fy = o.sum[1][g], fz = o.sum[2][g], tx = o.sum[3][g], ty = o.sum[4][g], tz = o.sum[5][g];
    if (last != first) {  // continued with the pairs after the first thread's share
      const std::uint32_t j0 = jstart[g], j1 = jstart[g + 1], i0 = istart[g], i1 = istart[g + 1];
      const std::uint32_t q1 = static_cast<std::uint32_t>(std::min(C.size(), share[first + 1] * kChunk));
      std::uint32_t q = j0;
      while (q < j1 && jpair[q] < q1) ++q;  // jpair is increasing for each grain
      for (; q < j1; ++q) {
        const std::uint32_t p = jpair[q];
        fx += Cfx[p];
        fy += Cfy[p];
        fz += Cfz[p];
        tx += Ctjx[p];
        ty += Ctjy[p];
        tz += Ctjz[p];
      }
      for (std::uint32_t p = std::max(i0, q1); p < i1; ++p) {
        fx -= Cfx[p];
        fy -= Cfy[p];
        fz -= Cfz[p];
        tx += Ctix[p];
        ty += Ctiy[p];
        tz += Ctiz[p];
      }
    }
    Pfx[g] = fx;
    Pfy[g] = fy;
    Pfz[g] = fz;
    Ptx[g] = tx;
    Pty[g] = ty;
    Ptz[g] = tz;
  };
  if (!settled) {
    // The grains of the thread's chunks, as in the packing and the
    // first pass, so that each grain's lines stay with one core.  A grain is
    // the thread's own when its first and last pairs are both in the thread's
    // share [p_lo, p_hi); one without pairs too, whose sum is the +0 of
    // evaluate's fill, as its force.  One plain loop per block of grains
    // finishes the own ones (written out again: with a lambda shared with
    // finish, two threads were 15 % slower) and lists the others; the
    // block's own grains then go to the hook, as a range when they are all
    // of the block.  (Not `omp simd`: GCC 12's vector version of it broke
    // the determinism tests with two threads, two runs differing; not
    // investigated further.)
    Scratch& o = *I.scratch_[static_cast<std::size_t>(t)];
    std::vector<std::uint32_t>& wait = o.shared;
    wait.clear();
    const auto [g_begin, g_end] = grain_share(t, team);
    const long gb = static_cast<long>(g_begin), ge = static_cast<long>(g_end);
    const std::uint32_t p_lo = static_cast<std::uint32_t>(std::min(C.size(), share[t] * kChunk)),
                        p_hi = static_cast<std::uint32_t>(std::min(C.size(), share[t + 1] * kChunk));
    const double* __restrict S0 = o.sum[0].data();
    const double* __restrict S1 = o.sum[1].data();
    const double* __restrict S2 = o.sum[2].data();
    const double* __restrict S3 = o.sum[3].data();
    const double* __restrict S4 = o.sum[4].data();
    const double* __restrict S5 = o.sum[5].data();
    std::uint32_t own[kGrainBlock];
    for (long b0 = gb; b0 < ge; b0 += static_cast<long>(kGrainBlock)) {
      const long b1 = std::min(ge, b0 + static_cast<long>(kGrainBlock));
      std::size_t k = 0;
      for (long g = b0; g < b1; ++g) {
        if (first_pair[g] >= p_lo && last_pair[g] < p_hi) {
          Pfx[g] = S0[g];
          Pfy[g] = S1[g];
          Pfz[g] = S2[g];
          Ptx[g] = S3[g];
          Pty[g] = S4[g];
          Ptz[g] = S5[g];
          own[k++] = static_cast<std::uint32_t>(g);
        } else {
          wait.push_back(static_cast<std::uint32_t>(g));
        }
      }
      if (h == nullptr) continue;
      if (k == static_cast<std::size_t>(b1 - b0))
        h->after_forces(P, static_cast<std::size_t>(b0), static_cast<std::size_t>(b1));
      else if (k > 0)
        h->after_forces_list(P, own, k);
    }
    return;
  }
  std::size_t total = 0;
  for (int u = 0; u < team; ++u) total += I.scratch_[static_cast<std::size_t>(u)]->shared.size();
  const std::size_t m = static_cast<std::size_t>(team), k0 = total * static_cast<std::size_t>(t) / m,
                    k1 = total * static_cast<std::size_t>(t + 1) / m;
  std::size_t base = 0;  // the lists one after the other, in thread order
  for (int u = 0; u < team && base < k1; ++u) {
    const std::vector<std::uint32_t>& list = I.scratch_[static_cast<std::size_t>(u)]->shared;
    const std::size_t q0 = std::max(k0, base), q1 = std::min(k1, base + list.size());
    for (std::size_t k = q0; k < q1; ++k) {
      const long g = list[k - base];
      int first, last;
      threads_of(g, first, last);
      finish(g, first, last);
    }
    if (h != nullptr && q0 < q1) h->after_forces_list(P, list.data() + (q0 - base), q1 - q0);
    base += list.size();
  }
}

std::pair<std::size_t, std::size_t> System::grains_of_chunks(std::size_t c0, std::size_t c1, int t, int team) const {
  const std::size_t n = particles.size();
  auto first_i = [&](std::size_t c) { return c * kChunk < contacts.size() ? contacts.i[c * kChunk] : n; };
  return {t == 0 ? 0 : first_i(c0), t + 1 >= team ? n : first_i(c1)};
}

std::pair<std::size_t, std::size_t> System::grain_share(int t, int team) const {
  const Impl& I = *impl_;
  const std::size_t n = particles.size();
  if (team <= 1) return {0, n};
  const std::size_t u = static_cast<std::size_t>(t), m = static_cast<std::size_t>(team);
  if (I.share_begin_.size() != m + 1) return {n * u / m, n * (u + 1) / m};
  // the shares are non-decreasing and the store is sorted by i, so the
  // ranges are too (also after a rebuild changed the store since)
  return grains_of_chunks(I.share_begin_[u], I.share_begin_[u + 1], t, team);
}

void System::compute_forces() { evaluate(nullptr, false); }

void System::compute_forces(StepHooks& hooks) {
  struct Stepping {  // the energy budget counts this evaluation's work (a step)
    bool& on;
    ~Stepping() { on = false; }
  } stepping{impl_->stepping_};
  stepping.on = true;
  hooks.before_pass(*this);
  evaluate(&hooks, hooks.has_before_forces());
  hooks.after_pass(*this);
  if (impl_->energy_on_) account_energy_step();
}

void System::evaluate(StepHooks* h, bool before) {
  Impl& I = *impl_;
  if (neighbours.range != list_range()) neighbours.valid = false;  // policy or skin changed
  const bool indexed = I.by_i_start_.size() == particles.size() + 1 && I.by_j_pair_.size() == contacts.size();
  if (before && !(neighbours.scannable(particles) && indexed)) {
    // no list to check in the team's pass (the first step, a set-up change):
    // the grains' first hook alone first, then the evaluation as usual
    h->before_forces(particles, 0, particles.size());
    before = false;
  }
  // With before, the list is checked after the team's first pass (below).
  if (!before) maintain_neighbours(h);
  StepHooks* const after = h != nullptr && h->has_after_forces() ? h : nullptr;
  // Pointers to the store's history columns (the store may have reallocated).
  const std::size_t ncol = contacts.history.size();
  I.hist_cols_.resize(ncol);
  for (std::size_t c = 0; c < ncol; ++c) I.hist_cols_[c] = contacts.history[c].data();
  const std::size_t nchunks = (contacts.size() + kChunk - 1) / kChunk;
  I.chunks_.resize(nchunks);
  const int nt = std::max(1, threads);
  if (I.scratch_config_ != I.laws_generation_) {  // a new composition: history buffers resized
    I.scratch_.clear();
    I.scratch_config_ = I.laws_generation_;
  }
  while (I.scratch_.size() < static_cast<std::size_t>(nt)) {
    I.scratch_.push_back(std::make_unique<Scratch>());
    I.scratch_.back()->configure(I.laws_, ncol);
  }

  Particles& P = particles;
  ContactStore& C = contacts;
  I.packed_pos_.resize(std::max<std::size_t>(P.size(), 1));
  I.packed_kin_.resize(std::max<std::size_t>(P.size(), 1));
  const bool vec = vector_path && vector_path_compiled();
  const Kernel K{P.sx.data(), P.sy.data(), P.sz.data(), P.radius.data(), P.mass.data(),
                 P.vx.data(), P.vy.data(), P.vz.data(), P.wx.data(), P.wy.data(), P.wz.data(),
                 C.i.data(), C.j.data(), C.shx.data(), C.shy.data(), C.shz.data(), I.pair_ends_.data(), C.state.data(),
                 I.hist_cols_.data(), ncol, C.size(),
                 C.fx.data(), C.fy.data(), C.fz.data(), C.fn.data(), C.tix.data(), C.tiy.data(), C.tiz.data(),
                 C.tjx.data(), C.tjy.data(), C.tjz.data(),
                 I.packed_pos_.data()->v, I.packed_kin_.data()->v,
                 cell.L[0], cell.L[1], cell.L[2], cell.rate(0), cell.rate(1), cell.rate(2),
                 std::max(interaction_range(), closing_band()), dt,
                 vec,
                 vec && (nt > 1 || P.size() * (sizeof(pipeline::PackedPos) + sizeof(pipeline::PackedKin)) > kPrefetchBytes),
                 I.energy_on_ ? I.energy_col_ : pipeline::kNoEnergy, I.stepping_};
  if (I.energy_on_ && I.energy_chunks_.size() < nchunks) I.energy_chunks_.resize(nchunks);
  // One team for the whole evaluation.  Thread t evaluates the chunks
  // [c_t, c_t+1) (fixed chunk boundaries, contiguous shares, in chunk order)
  // and adds their pair results to its own sums of the grains (one thread:
  // the grains' force and torque arrays): for a grain whose pairs all belong
  // to one thread, that sum is the left fold over its pairs in pair order,
  // the grain's force.  The threads after the first also leave their pair
  // results in the store; after the barrier, a grain whose pairs belong to
  // several threads continues the sum of the first of them with its pairs of
  // the others, read back from the store (gather_forces).  So every sum is
  // the same fold whatever the number of threads and the shares.
  const std::size_t ng = P.size();
  for (int t = nt > 1 ? 0 : 1; t < nt; ++t)
    for (auto& v : I.scratch_[static_cast<std::size_t>(t)]->sum) v.resize(ng);
  I.share_begin_.assign(static_cast<std::size_t>(nt) + 1, nchunks);
  if (I.chunk_rate_.size() != static_cast<std::size_t>(nt)) {  // equal shares to start with
    I.chunk_rate_.assign(static_cast<std::size_t>(nt), 1.0);
  }
  I.chunk_seconds_.assign(static_cast<std::size_t>(nt), 0.0);
  const bool pack = K.vector_path;
  const bool select_store = 10 * sizeof(double) * contacts.size() > select_store_bytes;
  int team_size = 1;
  bool rebuild = false;  // before: the list needs a rebuild after the first pass (the team stops there)
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
#else
    const int t = 0, team = 1;
#endif
    Scratch& s = *I.scratch_[static_cast<std::size_t>(t)];
    // shares in proportion to the threads' measured rates (the threads after
    // the first also store pair results; the cores of a shared host are not
    // equally fast): the sums do not depend on the shares
    const std::size_t c0 = split(nchunks, I.chunk_rate_, team, t), c1 = split(nchunks, I.chunk_rate_, team, t + 1);
    I.share_begin_[static_cast<std::size_t>(t)] = c0;
    // the thread's working time (not its waits at the barriers), for its rate
    double busy = 0.0;
#ifdef _OPENMP
    double w0 = omp_get_wtime();
#endif
    auto barrier = [&] {  // the team's barrier; the time before it is work
#ifdef _OPENMP
      busy += omp_get_wtime() - w0;
#endif
#pragma omp barrier
#ifdef _OPENMP
      w0 = omp_get_wtime();
#endif
    };
    auto gather = [&](bool settled) { gather_forces(after, team, t, settled); };
    // the thread's grains, as grain_share() will give them to the gather
    // (which cannot be asked yet: the other threads may still be writing
    // their shares' beginnings)
    const auto [g0, g1] = grains_of_chunks(c0, c1, t, team);
    bool stop = false;
    if (before) {
      // one pass over the thread's grains, a block at a time (in L1): the
      // hook, the packed copies, the list's displacement scan; then a
      // barrier, and every thread takes the same decision from the scans
      NeighbourList::Scan sc;
      for (std::size_t b0 = g0; b0 < g1; b0 += kGrainBlock) {
        const std::size_t b1 = std::min(g1, b0 + kGrainBlock);
        h->before_forces(P, b0, b1);
        if (pack) pipeline::pack_grains(P, I.packed_pos_.data(), I.packed_kin_.data(), b0, b1);
        sc.merge(neighbours.scan(P, cell, b0, b1));
      }
      s.scan = sc;
      barrier();
      NeighbourList::Scan all;
      for (int u = 0; u < team; ++u) all.merge(I.scratch_[static_cast<std::size_t>(u)]->scan);
      stop = neighbours.needs_rebuild(all, cell);
      if (stop && t == 0) rebuild = true;
    } else if (pack) {  // the packed copies for the vector path, then a barrier
      pipeline::pack_grains(P, I.packed_pos_.data(), I.packed_kin_.data(), g0, g1);
      barrier();
    }
    if (t == 0) team_size = team;
    if (!stop) {  // (the same for every thread)
      // one thread: the sums are the grains' force and torque arrays; a team:
      // each thread's own (in its cache), the grains' arrays written by the
      // gather, each by the thread of its range
      pipeline::GrainSums sums{P.fx.data(), P.fy.data(), P.fz.data(), P.tx.data(), P.ty.data(), P.tz.data()};
      if (team == 1) {
        for (auto* v : {&P.fx, &P.fy, &P.fz, &P.tx, &P.ty, &P.tz}) std::fill(v->begin(), v->end(), 0.0);
      } else {
        // its pairs name grains from the first i of its share on
        // (and from its first grain on: the gather takes a grain without
        // pairs in its range as its own, with this +0 as the force)
        const std::size_t gi = std::min(g0, c0 < c1 ? contacts.i[c0 * kChunk] : ng);
        for (auto& v : s.sum) std::fill(v.begin() + static_cast<long>(gi), v.end(), 0.0);
        sums = {s.sum[0].data(), s.sum[1].data(), s.sum[2].data(), s.sum[3].data(), s.sum[4].data(), s.sum[5].data()};
      }
      // the store gets every pair when looked at; else, from the threads after
      // the first, the pairs of the grains that continue (their first pair is
      // in an earlier share), which gather_forces reads back — all their pairs
      // while the store's forces fit in a cache (selecting costs more there)
      const std::uint32_t store_before = store_pair_forces ? pipeline::kStoreAll
                                         : t == 0          ? 0u
                                         : select_store    ? static_cast<std::uint32_t>(c0 * kChunk)
                                                           : pipeline::kStoreAll;
      for (std::size_t c = c0; c < c1; ++c)
        pipeline::evaluate_chunk(K, I.laws_, s, c, I.chunks_[c], sums, store_before,
                                 I.energy_on_ ? &I.energy_chunks_[c] : nullptr);
      // the grains whose pairs are all the thread's own, then (after the
      // barrier) those shared between threads.  The own ones go to the hooks
      // before the barrier only on the vector path, whose chunks read the
      // packed copies: the portable path's read the grains' arrays.
      if (pack) gather(false);
      barrier();
      if (!pack) {
        gather(false);
        barrier();
      }
      gather(true);
#ifdef _OPENMP
      I.chunk_seconds_[static_cast<std::size_t>(t)] = busy + (omp_get_wtime() - w0);
#endif
    }  // !stop
  }
  if (rebuild) {  // the grains have moved: the rebuild, then the evaluation as usual
    evaluate(h, false);
    return;
  }
  if (team_size > 1)
    for (int t = 0; t < team_size; ++t) {
      const std::size_t u = static_cast<std::size_t>(t);
      update_rate(I.chunk_rate_[u], static_cast<double>(I.share_begin_[u + 1] - I.share_begin_[u]), I.chunk_seconds_[u]);
    }
  // Chunk results, combined in chunk order.
  I.virial_ = Sym3{};
  I.counts_ = InteractionCounts{};
  I.max_k_over_m_ = 0.0;
  double omax = 0.0;
  std::uint32_t opair = 0;
  for (const detail::ChunkResult& r : I.chunks_) {
    for (int k = 0; k < 6; ++k) I.virial_[k] += r.virial[k];
    I.counts_.touching += r.counts.touching;
    I.counts_.distant += r.counts.distant;
    I.counts_.sliding += r.counts.sliding;
    I.counts_.in_range += r.counts.in_range;
    I.max_k_over_m_ = std::max(I.max_k_over_m_, r.kmax);
    if (r.omax > omax) {
      omax = r.omax;
      opair = r.opair;
    }
  }
  const bool finite = std::isfinite(I.virial_[0] + I.virial_[1] + I.virial_[2] + I.virial_[3] + I.virial_[4] + I.virial_[5]);
  if (!finite || omax > max_overlap_fraction) {
    std::ostringstream m;
    m << "simulation blew up at step " << step << " (t = " << time << " s): ";
    if (!finite)
      m << "non-finite forces";
    else
      m << "grains " << particles.id[contacts.i[opair]] << " and " << particles.id[contacts.j[opair]]
        << " overlap by " << 100.0 * omax << "% of the smaller radius (limit " << 100.0 * max_overlap_fraction
        << "%)";
    const double tcrit = I.max_k_over_m_ > 0 ? 1.0 / std::sqrt(I.max_k_over_m_) : 0.0;
    m << ". Likely cause: the time step dt = " << dt << " s is too large for the stiffest contact";
    if (tcrit > 0) m << " (sqrt(m*/k_N) = " << tcrit << " s, dt should be well below it)";
    m << ", or an initial configuration with large overlaps.";
    throw SimulationError(m.str());
  }
  if (I.energy_on_) collect_energy(I.stepping_);
  forces_valid = true;
}

}  // namespace wetdem
