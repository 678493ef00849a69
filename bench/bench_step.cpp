// One whole time step (neighbour maintenance, all forces, integration, cell)
// on the dense packing of the performance issue, reported as
// particle-steps per second (counter "particle_steps/s").
//
//   build/bin/bench_step --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "bench_support.hpp"

namespace {

using namespace wetdem;

void run_steps(benchmark::State& state, const bench::Composition& laws, int replicate, int threads) {
  System s;
  bench::load_dense_packing(s, laws, replicate);
  s.threads = threads;
  auto integrator = bench::make_verlet();
  for (int k = 0; k < 200; ++k) integrator->step(s);  // warm-up: first rebuild, history formed
  const long rebuilds0 = s.neighbours.rebuilds();
  for (auto _ : state) integrator->step(s);
  const double n = static_cast<double>(s.particles.size());
  state.counters["particle_steps/s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["N"] = n;
  state.counters["contacts"] = static_cast<double>(s.counts().touching);
  state.counters["pairs"] = static_cast<double>(s.contacts.size());
  state.counters["rebuilds"] = static_cast<double>(s.neighbours.rebuilds() - rebuilds0);
}

void BM_Step_Linear_4000(benchmark::State& st) { run_steps(st, bench::linear_composition(), 1, 1); }
BENCHMARK(BM_Step_Linear_4000)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

}  // namespace
