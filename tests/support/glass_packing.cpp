// Glass beads of the paper for protocol tests (see glass_packing.hpp).
#include "glass_packing.hpp"

#include <cmath>

#include "test_support.hpp"

namespace wetdem::test {

Scales glass_scales() {
  Scales sc;
  sc.a = kA;
  sc.rho = 2500;
  sc.m_a = sc.rho * M_PI * kA * kA * kA / 6;
  sc.F0 = M_PI * kA * kGamma;
  sc.D_r = std::cbrt(kVm);
  sc.E = 7e10;
  sc.nu = 0.3;
  sc.K_N = NAN;
  return sc;
}

std::vector<std::pair<std::string, nlohmann::json>> reference_laws(double zeta_roll) {
  return {{"hertz", {{"E", 7e10}, {"nu", 0.3}}},
          {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
          {"viscous", {{"zeta", 0.98}, {"zeta_roll", zeta_roll}}},
          {"capillary_maugis", {{"V_m", kVm}, {"gamma", kGamma}}}};
}

void glass_system(System& s, std::size_t n) {
  std::vector<Grain> g(n, Grain{{0, 0, 0}, 0.5 * kA});
  setup(s, {1, 1, 1}, g, reference_laws(1e-3), 2500.0, 0.2 * kA);
  s.time_step = TimeStepPolicy{0.0, 0.1, 1e-8};
  s.dt = 1e-8;
  s.sort_interval = 20;
}

const nlohmann::json kLoose = {{"tol_force", 1e-3}, {"tol_moment", 1e-3}, {"tol_stress", 1e-3}, {"tol_kinetic", 1e-6}};

nlohmann::json with(nlohmann::json base, const nlohmann::json& more) {
  for (auto it = more.begin(); it != more.end(); ++it) base[it.key()] = it.value();
  return base;
}

}  // namespace wetdem::test
