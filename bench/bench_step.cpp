// One whole time step (neighbour maintenance, all forces, integration, cell)
// on the dense packing of the performance issue (bench/data, N = 4000,
// Φ = 0.62; replicated 2×2×2 for N = 32000), reported as particle-steps per
// second (counter "particle_steps/s").  Configuration: diameter 1, density 1,
// Hertz E = 1e5, ν = 0.3, μ = 0.3, ζ = 0.1, dt = 3.5e-4, skin 0.2, fixed cell;
// "Reference" adds capillary_maugis with V_m = 1e-3 (D_r = 0.1), γ = 1.
// Argument "store": 1 writes every pair's force into the store at every step
// (System::store_pair_forces, as when every step is looked at); 0 at every
// 100th step only, as the compress protocol does (its default check_every).
// "Integrator": the HMV case with each integrator (0 velocity_verlet, 1 gear,
// 2 fire quenching at every step).
// "EnergyBudget": the Reference case with the energy budget on (docs/energy.md).
//
//   build/bin/bench_step --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "bench_support.hpp"

namespace {

using namespace wetdem;

void run_steps(benchmark::State& state, const bench::Composition& laws, int replicate, int threads, bool store,
               std::unique_ptr<Integrator> integrator = bench::make_verlet(), bool energy = false) {
  System s;
  bench::load_dense_packing(s, laws, replicate);
  if (energy) s.set_energy_budget(true);
  s.threads = threads;
  for (int k = 0; k < 300; ++k) integrator->step(s);  // warm-up: first rebuild and sort, history formed
  const long rebuilds0 = s.neighbours.rebuilds();
  long k = 0;
  for (auto _ : state) {
    s.store_pair_forces = store || ++k % 100 == 0;
    integrator->step(s);
  }
  const double n = static_cast<double>(s.particles.size());
  state.counters["particle_steps/s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["N"] = n;
  state.counters["contacts"] = static_cast<double>(s.counts().touching);
  state.counters["in_reach"] = static_cast<double>(s.counts().in_range);
  state.counters["pairs"] = static_cast<double>(s.contacts.size());
  state.counters["rebuilds"] = static_cast<double>(s.neighbours.rebuilds() - rebuilds0);
}

void BM_Step_Linear(benchmark::State& st) { run_steps(st, bench::linear_composition(), 1, 1, st.range(0) != 0); }
void BM_Step_HertzMindlinViscous(benchmark::State& st) {
  run_steps(st, bench::hertz_mindlin_viscous(), static_cast<int>(st.range(0)), static_cast<int>(st.range(1)),
            st.range(2) != 0);
}
void BM_Step_Reference(benchmark::State& st) {
  run_steps(st, bench::reference_composition(), static_cast<int>(st.range(0)), static_cast<int>(st.range(1)),
            st.range(2) != 0);
}

void BM_Step_Integrator(benchmark::State& st) {
  const char* names[] = {"velocity_verlet", "gear", "fire"};
  const nlohmann::json params = st.range(0) == 2 ? nlohmann::json{{"active", "always"}} : nlohmann::json(nullptr);
  run_steps(st, bench::hertz_mindlin_viscous(), 1, static_cast<int>(st.range(1)), false,
            bench::make_integrator(names[st.range(0)], params));
}

void BM_Step_EnergyBudget(benchmark::State& st) {
  run_steps(st, bench::reference_composition(), 1, static_cast<int>(st.range(0)), false, bench::make_verlet(), true);
}

BENCHMARK(BM_Step_Linear)->ArgName("store")->Arg(0)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
// args: replication per axis (1: N = 4000, 2: N = 32000), threads, store
BENCHMARK(BM_Step_HertzMindlinViscous)
    ->ArgNames({"rep", "threads", "store"})
    ->Args({1, 1, 0})->Args({1, 2, 0})->Args({2, 1, 0})->Args({2, 2, 0})->Args({1, 1, 1})->Args({1, 2, 1})
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Step_Reference)
    ->ArgNames({"rep", "threads", "store"})
    ->Args({1, 1, 0})->Args({1, 2, 0})->Args({1, 1, 1})
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
// args: threads; Reference, N = 4000, store 0
BENCHMARK(BM_Step_EnergyBudget)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
// args: integrator (0 velocity_verlet, 1 gear, 2 fire), threads; HMV, N = 4000, store 0
BENCHMARK(BM_Step_Integrator)
    ->ArgNames({"integrator", "threads"})
    ->Args({0, 1})->Args({1, 1})->Args({2, 1})->Args({0, 2})->Args({1, 2})->Args({2, 2})
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

}  // namespace
