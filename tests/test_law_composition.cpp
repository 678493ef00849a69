// Compositions and parameters of the contact laws: check_composition refuses
// impossible compositions naming the laws; every parameter table is complete
// and invalid values are refused with the key; the recipe layer reports them
// with their JSON pointer; the two paper compositions run deterministically
// for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/scales.hpp"
#include "test_law_helpers.hpp"
#include "wetdem/run/recipe.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::lawtest;
using nlohmann::json;

#define EXPECT_HAS(text, piece) EXPECT_NE(std::string(text).find(piece), std::string::npos) << "message was: " << (text)

const json kHertz = {{"E", 7e10}, {"nu", 0.3}};
const json kMindlin = {{"nu", 0.3}, {"mu", 0.3}};
const json kLinear = {{"K_N", 1e5}};
const json kCap = {{"V_m", 1e-15}};
const json kRoll = {{"K_R", 1e-6}, {"mu_R", 2e-6}};

std::vector<LawSlot> slots(const Composition& c) {
  std::vector<LawSlot> s;
  for (const auto& [name, p] : c) s.push_back({name, test::make_law(name, p), {}});
  return s;
}

std::string refusal(const Composition& c) {
  try {
    check_composition(slots(c));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(LawComposition, RefusesTwoNormalLaws) {
  const std::string m = refusal({{"hertz", kHertz}, {"linear", kLinear}});
  EXPECT_HAS(m, "'hertz'");
  EXPECT_HAS(m, "'linear'");
  EXPECT_HAS(m, "normal");
  const std::string m2 = refusal({{"linear", kLinear}, {"viscous", {}}, {"hertz", kHertz}});
  EXPECT_HAS(m2, "'linear'");
  EXPECT_HAS(m2, "'hertz'");
}

TEST(LawComposition, RefusesTwoTangentialOrRollingLaws) {
  const std::string m = refusal({{"linear", kLinear}, {"mindlin", kMindlin}});
  EXPECT_HAS(m, "'linear'");
  EXPECT_HAS(m, "'mindlin'");
  EXPECT_HAS(m, "tangential");
  const std::string r = refusal({{"linear", kLinear}, {"rolling_pivoting", kRoll}, {"rolling_pivoting", kRoll}});
  EXPECT_HAS(r, "'rolling_pivoting'");
  EXPECT_HAS(r, "rolling");
}

TEST(LawComposition, RefusesTangentialOrRollingWithoutNormalLaw) {
  for (const char* law : {"mindlin", "rolling_pivoting"}) {
    const json p = std::string(law) == "mindlin" ? kMindlin : kRoll;
    const std::string alone = refusal({{law, p}});
    EXPECT_HAS(alone, std::string("'") + law + "'");
    EXPECT_HAS(alone, "normal law");
    const std::string with_cap = refusal({{"capillary_maugis", kCap}, {law, p}, {"viscous", {}}});
    EXPECT_HAS(with_cap, std::string("'") + law + "'");
    // the normal law must come before the law that needs its quantities
    const std::string late = refusal({{law, p}, {"hertz", kHertz}});
    EXPECT_HAS(late, std::string("'") + law + "'");
    EXPECT_HAS(late, "before");
  }
  EXPECT_HAS(refusal({{"viscous", {}}}), "'viscous'");
}

TEST(LawComposition, AcceptsThePaperCompositions) {
  EXPECT_EQ(refusal({{"hertz", kHertz}, {"mindlin", kMindlin}, {"viscous", {}}, {"capillary_maugis", kCap}}),
            "(accepted)");
  EXPECT_EQ(refusal({{"linear", kLinear}, {"viscous", {}}, {"capillary_maugis", kCap}, {"rolling_pivoting", kRoll}}),
            "(accepted)");
  EXPECT_EQ(refusal({{"hertz", kHertz}, {"rolling_pivoting", kRoll}}), "(accepted)");
  EXPECT_EQ(refusal({{"capillary_maugis", kCap}}), "(accepted)");  // cohesion alone: a gas of menisci
  // System::set_laws checks the same way
  System s;
  EXPECT_THROW(s.set_laws(slots({{"hertz", kHertz}, {"linear", kLinear}})), std::invalid_argument);
}

// A law whose declared scales do not hold (a scale reported as NaN, a bit
// this kernel does not know) is refused when the composition is set; the
// reduced units take each scale from the first law that reports it.
class ScaleLaw final : public ContactLaw {
 public:
  ScaleLaw(unsigned declared, double value) : declared_(declared), value_(value) {}
  unsigned roles() const override { return kRoleCohesion; }
  unsigned scales() const override { return declared_; }
  double scale(LawScale which) const override { return (declared_ & which) ? value_ : NAN; }
  void compute(const ContactBatch&) const override {}

 private:
  unsigned declared_;
  double value_;
};

std::string scale_refusal(std::vector<std::pair<std::string, std::shared_ptr<const ContactLaw>>> laws) {
  std::vector<LawSlot> s;
  for (auto& [name, law] : laws) s.push_back({name, law, {}});
  try {
    check_composition(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(LawComposition, ScalesAreCheckedWhenComposed) {
  const auto cap = test::make_law("capillary_maugis", kCap);
  EXPECT_EQ(scale_refusal({{"capillary_maugis", cap}, {"mine", std::make_shared<ScaleLaw>(kScaleYoungModulus, 1.0)}}),
            "(accepted)");
  const std::string nan = scale_refusal({{"mine", std::make_shared<ScaleLaw>(kScaleRuptureDistance, NAN)}});
  EXPECT_HAS(nan, "'mine'");
  EXPECT_HAS(nan, "D_r");
  const auto second = std::make_shared<ScaleLaw>(kScaleGammaCosTheta, 0.5);
  EXPECT_EQ(scale_refusal({{"capillary_maugis", cap}, {"mine", second}}), "(accepted)");
  EXPECT_DOUBLE_EQ(make_scales(1e-4, 2500, {cap, second}).F0, M_PI * 1e-4 * 0.0727);
  EXPECT_DOUBLE_EQ(make_scales(1e-4, 2500, {second, cap}).F0, M_PI * 1e-4 * 0.5);
  const std::string unknown = scale_refusal({{"mine", std::make_shared<ScaleLaw>(1u << 20, 1.0)}});
  EXPECT_HAS(unknown, "'mine'");
  EXPECT_HAS(unknown, "does not know");
  // the protocols' reduced units come from the declared scales
  const auto hertz = test::make_law("hertz", kHertz);
  const Scales sc = make_scales(1e-4, 2500, {hertz, cap});
  EXPECT_DOUBLE_EQ(sc.F0, M_PI * 1e-4 * 0.0727);
  EXPECT_DOUBLE_EQ(sc.D_r, std::cbrt(1e-15));
  EXPECT_DOUBLE_EQ(sc.E, 7e10);
  EXPECT_DOUBLE_EQ(sc.nu, 0.3);
  EXPECT_TRUE(std::isnan(sc.K_N));
  EXPECT_DOUBLE_EQ(make_scales(1e-4, 2500, {hertz, cap}, 2.0).F0, 2.0);  // /scales/F0
  EXPECT_TRUE(std::isnan(make_scales(1e-4, 2500, {hertz}).F0));          // no capillary law: no F0
}

TEST(LawComposition, DeclarationsOfTheLaws) {
  struct Decl {
    const char* name;
    json params;
    unsigned roles, provides, needs;
    std::vector<std::string> history;
  };
  const Decl decls[] = {
      {"hertz", kHertz, kRoleNormal, kQuantityFnElastic | kQuantityKn, 0, {}},
      {"mindlin", kMindlin, kRoleTangential, 0, kQuantityFnElastic | kQuantityKn, {"ft_x", "ft_y", "ft_z", "kt"}},
      {"capillary_maugis", kCap, kRoleCohesion, 0, 0, {"bridge"}},
      {"rolling_pivoting", kRoll, kRoleRolling, 0, kQuantityFnElastic, {"mr_x", "mr_y", "mr_z", "mp"}},
  };
  for (const Decl& d : decls) {
    auto law = test::make_law(d.name, d.params);
    EXPECT_EQ(law->roles(), d.roles) << d.name;
    EXPECT_EQ(law->provides(), d.provides) << d.name;
    EXPECT_EQ(law->needs(), d.needs) << d.name;
    std::vector<std::string> h;
    for (const auto& c : law->history()) {
      h.push_back(c.name);
      EXPECT_FALSE(c.unit.empty()) << d.name << "." << c.name;
    }
    EXPECT_EQ(h, d.history) << d.name;
    // parameter table: every entry documented with a unit
    const ModuleDescriptor* m = test::loader().find(ModuleKind::ContactLaw, d.name).descriptor;
    EXPECT_EQ(m->abi_version, kAbiVersion);
    EXPECT_STREQ(m->name, d.name);
    ASSERT_GT(m->n_params, 0u);
    for (std::size_t k = 0; k < m->n_params; ++k) {
      EXPECT_GT(std::string(m->params[k].description).size(), 10u) << d.name << "/" << m->params[k].name;
      EXPECT_FALSE(std::string(m->params[k].unit).empty()) << d.name << "/" << m->params[k].name;
    }
  }
}

std::string param_error(const char* law, const json& p) {
  try {
    test::make_law(law, p);
  } catch (const io::RecipeError& e) {
    return e.what();
  } catch (const ParamError& e) {
    return e.key() + ": " + e.what();
  }
  return "(accepted)";
}

TEST(LawComposition, InvalidParametersAreRefused) {
  struct Bad {
    const char* law;
    json params;
    const char* key;
  };
  const Bad bad[] = {
      {"hertz", {{"E", 0.0}}, "/E"},
      {"hertz", {{"E", -7e10}}, "/E"},
      {"hertz", {{"E", "big"}}, "/E"},
      {"hertz", {{"nu", 0.6}}, "/nu"},
      {"hertz", {{"nu", -1.0}}, "/nu"},
      {"hertz", {{"E_star", 1e10}}, "E_star"},
      {"mindlin", {{"mu", -0.1}}, "/mu"},
      {"mindlin", {{"nu", 0.51}}, "/nu"},
      {"capillary_maugis", json::object(), "/V_m"},
      {"capillary_maugis", {{"V_m", 0.0}}, "/V_m"},
      {"capillary_maugis", {{"V_m", -1e-15}}, "/V_m"},
      {"capillary_maugis", {{"V_m", 1e-15}, {"gamma", 0.0}}, "/gamma"},
      {"capillary_maugis", {{"V_m", 1e-15}, {"theta", 2.0}}, "/theta"},
      {"capillary_maugis", {{"V_m", 1e-15}, {"theta", -0.1}}, "/theta"},
      {"rolling_pivoting", {{"mu_R", 1e-6}}, "/K_R"},
      {"rolling_pivoting", {{"K_R", 1e-6}}, "/mu_R"},
      {"rolling_pivoting", {{"K_R", 0.0}, {"mu_R", 1e-6}}, "/K_R"},
      {"rolling_pivoting", {{"K_R", 1e-6}, {"mu_R", -1e-6}}, "/mu_R"},
      {"rolling_pivoting", {{"K_R", 1e-6}, {"mu_R", 1e-6}, {"K_P_over_K_R", -1.0}}, "/K_P_over_K_R"},
      {"rolling_pivoting", {{"K_R", 1e-6}, {"mu_R", 1e-6}, {"mu_P_over_mu_R", -1.0}}, "/mu_P_over_mu_R"},
  };
  for (const Bad& b : bad) {
    const std::string m = param_error(b.law, b.params);
    EXPECT_NE(m, "(accepted)") << b.law << " " << b.params.dump();
    EXPECT_HAS(m, b.key);
  }
  // limits that are allowed
  EXPECT_EQ(param_error("hertz", {{"nu", 0.5}}), "(accepted)");
  EXPECT_EQ(param_error("mindlin", {{"mu", 0.0}}), "(accepted)");
  EXPECT_EQ(param_error("capillary_maugis", {{"V_m", 1e-15}, {"theta", M_PI / 2}}), "(accepted)");
  EXPECT_EQ(param_error("rolling_pivoting", {{"K_R", 1e-6}, {"mu_R", 0.0}}), "(accepted)");
}

TEST(LawComposition, RecipeReportsLawErrorsWithTheirPointer) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "wetdem_test_law_composition";
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "grains.csv");
    f << "id,x,y,z,diameter\n0,1,1,1,1\n1,2.2,1,1,1\n";
  }
  auto recipe = [&](const json& laws) {
    return json{{"particles", {{"file", "grains.csv"}, {"density", 1.0}}},
                {"cell", {{"L", {4, 4, 4}}}},
                {"contact_laws", laws},
                {"time_step", {{"dt", 1e-3}}},
                {"protocol", json::array({{{"protocol", "dynamics"}, {"steps", 1}}})},
                {"modules", {{"paths", json::array({test::module_dir()})}}}};
  };
  auto error_of = [&](const json& laws) -> std::string {
    try {
      io::parse_recipe(recipe(laws), dir);
    } catch (const io::RecipeError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const json hz = {{"law", "hertz"}}, md = {{"law", "mindlin"}}, vs = {{"law", "viscous"}};
  const json cap = {{"law", "capillary_maugis"}, {"V_m", 1e-3}};
  EXPECT_EQ(error_of(json::array({hz, md, vs, cap})), "(accepted)");
  EXPECT_HAS(error_of(json::array({hz, {{"law", "mindlin"}, {"mu", -0.3}}})), "/contact_laws/1/mu");
  EXPECT_HAS(error_of(json::array({hz, md, {{"law", "capillary_maugis"}}})), "/contact_laws/2/V_m");
  const std::string two = error_of(json::array({hz, {{"law", "linear"}, {"K_N", 1e3}}}));
  EXPECT_HAS(two, "/contact_laws");
  EXPECT_HAS(two, "'hertz'");
  EXPECT_HAS(two, "'linear'");
  EXPECT_HAS(error_of(json::array({md})), "'mindlin'");
  // the resolved recipe carries the defaults of the laws
  const io::Recipe r = io::parse_recipe(recipe(json::array({hz, md, vs, cap})), dir);
  EXPECT_EQ(r.resolved["contact_laws"][0]["E"], 7e10);
  EXPECT_EQ(r.resolved["contact_laws"][1]["mu"], 0.3);
  EXPECT_EQ(r.resolved["contact_laws"][3]["gamma"], 0.0727);
  EXPECT_EQ(r.resolved["contact_laws"][3]["theta"], 0.0);
}

// A small wet system with a paper composition, integrated with 1 and 2 threads.
std::vector<double> run_small(const Composition& laws, int threads) {
  std::vector<test::Grain> g = test::random_grains(300, 8.0, 0.45, 0.55, 42, false);
  std::uint64_t seed = 3;
  auto uni = [&] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1p-53 - 0.5;
  };
  for (auto& q : g) q.v = {2.0 * uni(), 2.0 * uni(), 2.0 * uni()}, q.w = {0.5 * uni(), 0.5 * uni(), 0.5 * uni()};
  System s;
  test::setup(s, {8, 8, 8}, g, laws, 1.0, 0.1);
  s.threads = threads;
  s.dt = s.time_step.dt = 1e-3;
  auto integ = test::make_verlet();
  std::size_t touching = 0, distant = 0;
  for (int k = 0; k < 1500; ++k) {
    integ->step(s);
    touching += s.counts().touching;
    distant += s.counts().distant;
  }
  EXPECT_GT(touching, 1000u);
  EXPECT_GT(distant, 100u);
  std::vector<double> out;
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    out.push_back(s.particles.sx[k]);
    out.push_back(s.particles.vy[k]);
    out.push_back(s.particles.wz[k]);
  }
  for (double v : s.virial()) out.push_back(v);
  return out;
}

TEST(LawComposition, PaperCompositionsAreDeterministicAcrossThreads) {
  const Composition reference = {{"hertz", {{"E", 1e5}, {"nu", 0.3}}},
                                 {"mindlin", {{"nu", 0.3}, {"mu", 0.3}}},
                                 {"viscous", {{"zeta", 0.3}}},
                                 {"capillary_maugis", {{"V_m", 1e-3}, {"gamma", 1.0}}}};
  const Composition rr = {{"linear", {{"K_N", 1e3}, {"mu", 0.3}}},
                          {"viscous", {{"zeta", 0.3}}},
                          {"capillary_maugis", {{"V_m", 1e-3}, {"gamma", 1.0}}},
                          {"rolling_pivoting", {{"K_R", 2.5e-5 * 1e3}, {"mu_R", 0.02}}}};
  for (const Composition* c : {&reference, &rr}) {
    const std::vector<double> one = run_small(*c, 1), two = run_small(*c, 2);
    ASSERT_EQ(one.size(), two.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < one.size(); ++k) differ += one[k] != two[k];
    EXPECT_EQ(differ, 0u) << "bitwise the same for 1 and 2 threads";
  }
}

// A stage's parameters (/protocol/k/contact_laws) reach the kernel through
// System::replace_law: the contacts and their history stay, the next
// evaluation is that of a system composed with the new parameters, and a law
// that would change the composition or the reduced units is refused.
TEST(LawComposition, ReplaceLawKeepsTheHistoryAndActsFromTheNextEvaluation) {
  constexpr double kR = 0x1p-14, kL = 0x1p-9;
  const auto composition = [](double zeta) {
    return Composition{{"hertz", kHertz},
                       {"mindlin", kMindlin},
                       {"viscous", {{"zeta", zeta}, {"zeta_roll", 1e-3}}},
                       {"capillary_maugis", kCap}};
  };
  // overlapping grains, closing along x and sliding along y: a damped normal force and a growing tangential spring
  const std::vector<test::Grain> grains = {{{0.4 * kL, 0.5 * kL, 0.5 * kL}, kR, {0.01, 0.002, 0}},
                                           {{0.4 * kL + 1.999 * kR, 0.5 * kL, 0.5 * kL}, kR, {-0.01, 0, 0}}};
  const auto fn_of = [&](double zeta) {
    System fresh;
    test::setup(fresh, {kL, kL, kL}, grains, composition(zeta), 2500.0, 0.2 * kR);
    fresh.dt = 1e-9;
    fresh.compute_forces();
    return pair_result(fresh).fn;
  };
  System s;
  test::setup(s, {kL, kL, kL}, grains, composition(0.5), 2500.0, 0.2 * kR);
  s.dt = 1e-9;
  for (int k = 0; k < 5; ++k) s.compute_forces();  // the tangential spring has grown five increments
  const double fn_half = pair_result(s).fn;
  EXPECT_EQ(fn_half, fn_of(0.5));
  const std::size_t pairs = s.contacts.size();
  const auto history = s.contacts.history;
  ASSERT_GT(history.size(), 0u);
  double spring = 0;
  for (const auto& col : history) spring = std::max(spring, std::abs(col.at(find_pair(s, 0, 1))));
  EXPECT_GT(spring, 0.0);

  s.replace_law(2, test::make_law("viscous", {{"zeta", 0.1}, {"zeta_roll", 1e-3}}));
  EXPECT_EQ(s.contacts.size(), pairs);
  EXPECT_TRUE(s.contacts.history == history) << "the pairs' history is kept";
  EXPECT_EQ(pair_result(s).fn, fn_half) << "the stored forces are those of the last evaluation";
  s.compute_forces();
  const double fn_tenth = pair_result(s).fn;
  EXPECT_EQ(fn_tenth, fn_of(0.1)) << "the next evaluation is that of a system composed with zeta = 0.1";
  // F_N = F_N^E + 2 zeta sqrt(m* K_N) dh/dt: the dashpot part scales with zeta (the elastic part is the same)
  const double fn_zero = fn_of(0.0);
  EXPECT_NEAR((fn_half - fn_zero) / (fn_tenth - fn_zero), 5.0, 1e-8);
  EXPECT_GT(fn_half - fn_zero, 1e-3 * fn_zero);

  const auto refusal = [&](std::size_t k, const std::string& law, const json& p) -> std::string {
    try {
      s.replace_law(k, test::make_law(law, p));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_HAS(refusal(1, "viscous", json::object()), "other roles");
  EXPECT_HAS(refusal(1, "viscous", json::object()), "'mindlin'");
  EXPECT_HAS(refusal(3, "capillary_maugis", {{"V_m", 1e-15}, {"gamma", 0.05}}), "scales");
  EXPECT_HAS(refusal(3, "capillary_maugis", {{"V_m", 2e-15}}), "scales");  // D_r = V_m^(1/3)
  EXPECT_HAS(refusal(7, "viscous", json::object()), "no contact law 7");
  EXPECT_EQ(refusal(1, "mindlin", {{"nu", 0.3}, {"mu", 0.5}}), "(accepted)");
  EXPECT_EQ(s.contacts.size(), pairs);
}

}  // namespace
