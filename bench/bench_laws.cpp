// Contact laws alone and in the paper's two compositions, on a frozen batch of
// realistic pairs: the dense packing of N = 4000 (bench/data), run 200 steps
// with the composition so that the history columns are formed, then every pair
// of the store within reach is gathered into ContactBatch arrays exactly as the
// kernel does (core/src/pair_pipeline.cpp, evaluate_chunk), in batches of 128.  One
// iteration calls compute() on every batch; the counter "time/pair" is the
// time per pair of the batch (contacts and distant menisci alike).
//
// The batch's dt is scaled by 1e-9 so that repeated calls on the frozen
// geometry do not drive the incremental springs onto their thresholds: the
// history (and the fraction of sliding contacts) stays that of the snapshot.
//
//   build/bin/bench_laws --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

using namespace wetdem;

constexpr std::size_t kBatch = kMaxBatch;  // the kernel's chunk size

/// Allocator giving the alignment the batch contract promises (kBatchAlign);
/// batches start every kBatch elements, so each of them is aligned too.
template <class T>
struct Aligned {
  using value_type = T;
  Aligned() = default;
  template <class U>
  Aligned(const Aligned<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kBatchAlign)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(kBatchAlign)); }
  friend bool operator==(const Aligned&, const Aligned&) { return true; }
  friend bool operator!=(const Aligned&, const Aligned&) { return false; }
};
template <class T>
using AVec = std::vector<T, Aligned<T>>;

/// All pairs within reach, in SoA arrays, cut into batches of kBatch.
struct Frozen {
  std::size_t n = 0, touching = 0, sliding = 0;
  AVec<std::uint32_t> pair, i, j;
  AVec<double> nx, ny, nz, r, h, Rstar, mstar, inv_mstar, dvx, dvy, dvz, hdot, vcx, vcy, vcz, wrx, wry, wrz, wmx, wmy, wmz;
  AVec<double> fn_elastic, kn, k_step, fn, ftx, fty, ftz, mx, my, mz;
  AVec<std::uint64_t> flags;
  // history: per law name, its columns (indexed like the arrays above), copied
  // from the run's store; per law and batch, the pointers a batch carries
  // (contact_batch.hpp: batch-local columns, hist[c][k])
  std::map<std::string, std::vector<AVec<double>>> hist;
  std::map<std::string, std::vector<std::vector<double*>>> hist_ptr;
  std::vector<ContactBatch> batches;
  double dt = 0;
};

std::unique_ptr<Frozen> freeze(const bench::Composition& laws) {
  System s;
  bench::load_dense_packing(s, laws);
  auto integ = bench::make_verlet();
  for (int k = 0; k < 200; ++k) integ->step(s);

  auto f = std::make_unique<Frozen>();
  const Particles& P = s.particles;
  const ContactStore& C = s.contacts;
  const double L0 = s.cell.L[0], L1 = s.cell.L[1], L2 = s.cell.L[2];
  const double range = s.interaction_range();
  for (std::size_t p = 0; p < C.size(); ++p) {
    const std::uint32_t a = C.i[p], b = C.j[p];
    const double dx = L0 * (P.sx[b] + C.shx[p] - P.sx[a]);
    const double dy = L1 * (P.sy[b] + C.shy[p] - P.sy[a]);
    const double dz = L2 * (P.sz[b] + C.shz[p] - P.sz[a]);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double Ra = P.radius[a], Rb = P.radius[b];
    const double reach = Ra + Rb + range;
    if (r2 >= reach * reach) continue;
    const double r = std::sqrt(r2), inv = 1.0 / r;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double h = Ra + Rb - r;
    const double la = Ra - 0.5 * h, lb = Rb - 0.5 * h;
    const double dvx = P.vx[b] - P.vx[a], dvy = P.vy[b] - P.vy[a], dvz = P.vz[b] - P.vz[a];
    const double sx = la * P.wx[a] + lb * P.wx[b], sy = la * P.wy[a] + lb * P.wy[b], sz = la * P.wz[a] + lb * P.wz[b];
    f->pair.push_back(static_cast<std::uint32_t>(p));
    f->i.push_back(a);
    f->j.push_back(b);
    f->nx.push_back(nx);
    f->ny.push_back(ny);
    f->nz.push_back(nz);
    f->r.push_back(r);
    f->h.push_back(h);
    f->Rstar.push_back(Ra * Rb / (Ra + Rb));
    f->mstar.push_back(P.mass[a] * P.mass[b] / (P.mass[a] + P.mass[b]));
    f->inv_mstar.push_back((P.mass[a] + P.mass[b]) / (P.mass[a] * P.mass[b]));
    f->dvx.push_back(dvx);
    f->dvy.push_back(dvy);
    f->dvz.push_back(dvz);
    f->hdot.push_back(-(dvx * nx + dvy * ny + dvz * nz));
    f->vcx.push_back(dvx - (sy * nz - sz * ny));
    f->vcy.push_back(dvy - (sz * nx - sx * nz));
    f->vcz.push_back(dvz - (sx * ny - sy * nx));
    f->wrx.push_back(P.wx[a] - P.wx[b]);
    f->wry.push_back(P.wy[a] - P.wy[b]);
    f->wrz.push_back(P.wz[a] - P.wz[b]);
    f->wmx.push_back(0.5 * (P.wx[a] + P.wx[b]));
    f->wmy.push_back(0.5 * (P.wy[a] + P.wy[b]));
    f->wmz.push_back(0.5 * (P.wz[a] + P.wz[b]));
    f->flags.push_back(kInRange | (h > 0.0 ? kTouching : 0));
    f->touching += h > 0.0;
    f->sliding += (C.state[p] & kSliding) != 0;
  }
  f->n = f->pair.size();
  for (auto* v : {&f->fn_elastic, &f->kn, &f->k_step, &f->fn, &f->ftx, &f->fty, &f->ftz, &f->mx, &f->my, &f->mz})
    v->assign(f->n, 0.0);
  // history of each law, gathered from the store (columns "<law>.<name>")
  for (const LawSlot& slot : s.laws()) {
    auto& cols = f->hist[slot.name];
    for (std::size_t c : slot.columns) {
      AVec<double> col(f->n);
      for (std::size_t k = 0; k < f->n; ++k) col[k] = C.history[c][f->pair[k]];
      cols.push_back(std::move(col));
    }
    auto& ptr = f->hist_ptr[slot.name];
    for (std::size_t k0 = 0; k0 < f->n; k0 += kBatch) {
      ptr.emplace_back();
      for (auto& col : cols) ptr.back().push_back(col.data() + k0);
    }
  }
  f->dt = 1e-9 * s.dt;
  for (std::size_t k0 = 0; k0 < f->n; k0 += kBatch) {
    ContactBatch b;
    b.n = std::min(kBatch, f->n - k0);
    b.dt = f->dt;
    b.pair = &f->pair[k0], b.i = &f->i[k0], b.j = &f->j[k0];
    b.nx = &f->nx[k0], b.ny = &f->ny[k0], b.nz = &f->nz[k0], b.r = &f->r[k0], b.h = &f->h[k0];
    b.Rstar = &f->Rstar[k0], b.mstar = &f->mstar[k0], b.inv_mstar = &f->inv_mstar[k0];
    b.dvx = &f->dvx[k0], b.dvy = &f->dvy[k0], b.dvz = &f->dvz[k0], b.hdot = &f->hdot[k0];
    b.vcx = &f->vcx[k0], b.vcy = &f->vcy[k0], b.vcz = &f->vcz[k0];
    b.wrx = &f->wrx[k0], b.wry = &f->wry[k0], b.wrz = &f->wrz[k0];
    b.wmx = &f->wmx[k0], b.wmy = &f->wmy[k0], b.wmz = &f->wmz[k0];
    b.fn_elastic = &f->fn_elastic[k0], b.kn = &f->kn[k0], b.k_step = &f->k_step[k0], b.fn = &f->fn[k0];
    b.ftx = &f->ftx[k0], b.fty = &f->fty[k0], b.ftz = &f->ftz[k0];
    b.mx = &f->mx[k0], b.my = &f->my[k0], b.mz = &f->mz[k0];
    b.flags = &f->flags[k0];
    f->batches.push_back(b);
  }
  return f;
}

/// The paper's RR case in the units of the packing (diameter 1): linear
/// K_N = 1e4, ζ = 0.1, V_m = 1e-3, γ = 1, K_R = 2.5e-5 K_N a², μ_R = 0.02 a.
bench::Composition rr_composition() {
  return {{"linear", {{"K_N", 1e4}, {"mu", 0.3}}},
          {"viscous", {{"zeta", 0.1}}},
          {"capillary_maugis", {{"V_m", 1e-3}, {"gamma", 1.0}}},
          {"rolling_pivoting", {{"K_R", 2.5e-5 * 1e4}, {"mu_R", 0.02}}}};
}

Frozen& reference_batch() {
  static std::unique_ptr<Frozen> f = freeze(bench::reference_composition());
  return *f;
}
Frozen& rr_batch() {
  static std::unique_ptr<Frozen> f = freeze(rr_composition());
  return *f;
}

struct Slot {
  std::string name;
  std::shared_ptr<const ContactLaw> law;
};

std::vector<Slot> make(const bench::Composition& c) {
  std::vector<Slot> out;
  for (const auto& [name, p] : c) out.push_back({name, bench::make_law(name, p)});
  return out;
}

/// Times `timed` (a subset of the composition, in order) on the frozen batch;
/// the laws before the first timed one are run once to fill fn_elastic and kn.
void run(benchmark::State& state, Frozen& f, const bench::Composition& composition,
         const std::vector<std::string>& timed) {
  const std::vector<Slot> all = make(composition);
  std::vector<std::pair<const ContactLaw*, const std::vector<std::vector<double*>>*>> calls;
  bool started = false;
  for (const Slot& s : all) {
    const bool t = std::find(timed.begin(), timed.end(), s.name) != timed.end();
    started = started || t;
    auto& h = f.hist_ptr[s.name];
    if (h.empty()) h.resize(f.batches.size());  // a law without history
    if (t) {
      calls.push_back({s.law.get(), &h});
    } else if (!started) {  // prerequisites: once
      for (std::size_t q = 0; q < f.batches.size(); ++q) {
        f.batches[q].hist = h[q].data();
        s.law->compute(f.batches[q]);
      }
    }
  }
  for (auto _ : state) {
    for (std::size_t q = 0; q < f.batches.size(); ++q) {
      ContactBatch& b = f.batches[q];
      for (const auto& [law, h] : calls) {
        b.hist = (*h)[q].data();
        law->compute(b);
      }
    }
    benchmark::ClobberMemory();
  }
  state.counters["pairs"] = static_cast<double>(f.n);
  state.counters["touching"] = static_cast<double>(f.touching);
  state.counters["sliding"] = static_cast<double>(f.sliding);
  state.counters["time/pair"] = benchmark::Counter(
      static_cast<double>(f.n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Law_hertz(benchmark::State& s) {
  run(s, reference_batch(), bench::reference_composition(), {"hertz"});
}
void BM_Law_mindlin(benchmark::State& s) {
  run(s, reference_batch(), bench::reference_composition(), {"mindlin"});
}
void BM_Law_viscous(benchmark::State& s) {
  run(s, reference_batch(), bench::reference_composition(), {"viscous"});
}
void BM_Law_capillary_maugis(benchmark::State& s) {
  run(s, reference_batch(), bench::reference_composition(), {"capillary_maugis"});
}
void BM_Law_linear(benchmark::State& s) {
  run(s, rr_batch(), rr_composition(), {"linear"});
}
void BM_Law_rolling_pivoting(benchmark::State& s) {
  run(s, rr_batch(), rr_composition(), {"rolling_pivoting"});
}
void BM_Composition_reference(benchmark::State& s) {
  run(s, reference_batch(), bench::reference_composition(), {"hertz", "mindlin", "viscous", "capillary_maugis"});
}
void BM_Composition_RR(benchmark::State& s) {
  run(s, rr_batch(), rr_composition(), {"linear", "viscous", "capillary_maugis", "rolling_pivoting"});
}

BENCHMARK(BM_Law_hertz)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Law_mindlin)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Law_viscous)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Law_capillary_maugis)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Law_linear)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Law_rolling_pivoting)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Composition_reference)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Composition_RR)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace
