// Recipe validation: each class of error (with its JSON pointer), defaults,
// composition checks and --set overrides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "wetdem/run/recipe.hpp"
#include "wetdem/run/run.hpp"

using namespace wetdem;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// A folder with a 27-grain configuration file; the base recipe uses it.
fs::path fixture_dir() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / "wetdem_test_recipe";
    fs::create_directories(d);
    std::ofstream f(d / "grains.csv");
    f << "# 27 grains on a loose cubic lattice\nid,x,y,z,diameter\n";
    int id = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) f << id++ << "," << 1.5 * a + 0.75 << "," << 1.5 * b + 0.75 << "," << 1.5 * c + 0.75 << ",1\n";
    return d;
  }();
  return dir;
}

json base() {
  return json::parse(R"({
    "particles": {"file": "grains.csv", "density": 1.0},
    "cell": {"L": [4.5, 4.5, 4.5]},
    "contact_laws": [{"law": "linear", "K_N": 1000.0, "mu": 0.3}],
    "time_step": {"dt": 1e-3},
    "protocol": [{"protocol": "dynamics", "steps": 10}],
    "modules": {"paths": [")" + test::module_dir() + R"("]}
  })");
}

io::Recipe parse(const json& j, const std::vector<std::string>& sets = {}) {
  return io::parse_recipe(j, fixture_dir(), sets);
}

std::string error_of(const json& j, const std::vector<std::string>& sets = {}) {
  try {
    parse(j, sets);
  } catch (const io::RecipeError& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_HAS(text, piece) EXPECT_NE((text).find(piece), std::string::npos) << "message was: " << (text)

}  // namespace

TEST(Recipe, ValidRecipeIsResolvedWithDefaults) {
  const io::Recipe r = parse(base());
  EXPECT_EQ(r.laws.size(), 1u);
  EXPECT_EQ(r.resolved["contact_laws"][0]["K_T_over_K_N"], 1.0);
  EXPECT_EQ(r.resolved["neighbour"]["skin_over_a"], 0.2);
  EXPECT_EQ(r.resolved["integrator"]["name"], "velocity_verlet");
  EXPECT_EQ(r.resolved["protocol"][0]["every"], 100);
  EXPECT_EQ(r.resolved["output"]["checkpoint_minutes"], 5.0);
  EXPECT_EQ(r.resolved["seed"], 1);
  // paths are made absolute so that run.json is a valid recipe anywhere
  EXPECT_TRUE(fs::path(r.resolved["particles"]["file"].get<std::string>()).is_absolute());
  // the resolved recipe is itself valid and resolves to itself
  const io::Recipe again = io::parse_recipe(r.resolved, "/");
  EXPECT_EQ(again.resolved, r.resolved);
}

TEST(Recipe, IntegratorConstructorErrorsNameTheKey) {
  json j = base();
  j["modules"]["paths"].push_back(WETDEM_TEST_BAD_MODULE_DIR);
  j["integrator"] = {{"name", "picky"}, {"order", 4}};
  EXPECT_EQ(error_of(j), "/integrator/order: must be 3 or 5");
  j["integrator"]["order"] = 5;
  EXPECT_EQ(error_of(j), "(no error)");
}

TEST(Recipe, UnknownKeysAreRefusedEverywhere) {
  json j = base();
  j["colour"] = "red";
  EXPECT_HAS(error_of(j), "/colour: unknown key");
  j = base();
  j["particles"]["colour"] = 1;
  EXPECT_HAS(error_of(j), "/particles/colour: unknown key");
  j = base();
  j["contact_laws"][0]["friction"] = 0.3;
  EXPECT_HAS(error_of(j), "/contact_laws/0/friction: unknown key");
  j = base();
  j["protocol"][0]["stpes"] = 10;
  EXPECT_HAS(error_of(j), "/protocol/0/stpes: unknown key");
  j = base();
  j["output"]["vtu"] = true;
  EXPECT_HAS(error_of(j), "/output/vtu: unknown key (allowed here:");
}

TEST(Recipe, IntegratorModulesAreSelectedAndTheirParametersChecked) {
  json j = base();
  j["integrator"] = {{"name", "gear"}};
  EXPECT_EQ(parse(j).integrator.info.descriptor->name, std::string("gear"));
  j["integrator"] = {{"name", "fire"}};
  EXPECT_EQ(parse(j).resolved["integrator"]["active"], "stress_control");  // defaults filled in
  j["integrator"] = {{"name", "fire"}, {"f_alpha", 2.0}};
  EXPECT_EQ(error_of(j), "/integrator/f_alpha: must be <= 1, got 2");
  j["integrator"] = {{"name", "fire"}, {"active", "sometimes"}};
  EXPECT_HAS(error_of(j), "/integrator/active:");
  j["integrator"] = {{"name", "gear"}, {"order", 3}};
  EXPECT_HAS(error_of(j), "/integrator/order: unknown key");
  j["integrator"] = {{"name", "geer"}};
  EXPECT_HAS(error_of(j), "/integrator/name: no integrator module named 'geer'");
}

TEST(Recipe, WrongTypesAreRefused) {
  json j = base();
  j["contact_laws"][0]["mu"] = "0.3";
  EXPECT_EQ(error_of(j), "/contact_laws/0/mu: must be a number, got a string");
  j = base();
  j["protocol"][0]["steps"] = 10.5;
  EXPECT_EQ(error_of(j), "/protocol/0/steps: must be an integer, got 10.5");
  j = base();
  j["cell"]["L"] = 4.5;
  EXPECT_HAS(error_of(j), "/cell/L: must be an array of three edge lengths");
  j = base();
  j["contact_laws"] = json::object();
  EXPECT_HAS(error_of(j), "/contact_laws: must be an array");
  j = base();
  j["output"]["vtk"] = 1;
  EXPECT_EQ(error_of(j), "/output/vtk: must be true or false, got a number");
}

TEST(Recipe, OutOfRangeValuesAreRefusedWithTheValue) {
  json j = base();
  j["contact_laws"][0]["mu"] = -0.3;
  EXPECT_EQ(error_of(j), "/contact_laws/0/mu: must be >= 0, got -0.3");
  j = base();
  j["particles"]["density"] = 0;
  EXPECT_EQ(error_of(j), "/particles/density: must be > 0 kg/m^3, got 0");
  j = base();
  j["neighbour"] = {{"skin_over_a", -1}};
  EXPECT_EQ(error_of(j), "/neighbour/skin_over_a: must be > 0, got -1");
  j = base();
  j["protocol"][0]["control"] = "sideways";
  EXPECT_HAS(error_of(j), "/protocol/0/control: must be one of \"fixed\", \"pressure\", \"keep\", got \"sideways\"");
}

TEST(Recipe, MissingRequiredValuesAreNamed) {
  json j = base();
  j["contact_laws"][0].erase("K_N");
  EXPECT_EQ(error_of(j), "/contact_laws/0/K_N: required (N/m)");
  j = base();
  j.erase("protocol");
  EXPECT_HAS(error_of(j), "/protocol: required");
  j = base();
  j["cell"].erase("L");
  EXPECT_HAS(error_of(j), "/cell/L: required when the positions come from /particles/file");
  j = base();
  j["particles"] = {{"count", 10}, {"diameter", 1.0}};
  EXPECT_HAS(error_of(j), "/protocol/0: the grains have no positions yet");
  j = base();
  j["protocol"][0]["steps"] = 0;
  EXPECT_HAS(error_of(j), "/protocol/0/steps: give exactly one of steps > 0 or duration > 0");
}

TEST(Recipe, UnknownModulesAndImpossibleCompositionsAreRefused) {
  json j = base();
  j["contact_laws"][0]["law"] = "hooke";
  EXPECT_HAS(error_of(j), "/contact_laws/0/law: no contact_law module named 'hooke'");
  j = base();
  j["contact_laws"].push_back({{"law", "linear"}, {"K_N", 5.0}});
  EXPECT_HAS(error_of(j), "/contact_laws: contact laws 'linear' and 'linear' both provide the normal force");
  j = base();
  j["contact_laws"] = json::array({{{"law", "viscous"}}, {{"law", "linear"}, {"K_N", 1.0}}});
  EXPECT_HAS(error_of(j), "/contact_laws: contact law 'viscous' needs");
  EXPECT_HAS(error_of(j), "put a normal law");
  j = base();
  j["protocol"][0]["protocol"] = "levitate";
  EXPECT_HAS(error_of(j), "/protocol/0/protocol: no protocol module named 'levitate'");
}

TEST(Recipe, SetOverridesAreAppliedAndValidated) {
  const io::Recipe r = parse(base(), {"/contact_laws/0/mu=0.5", "/protocol/0/steps=20", "/title=\"hello world\"",
                                      "/output/vtk=false"});
  EXPECT_EQ(r.resolved["contact_laws"][0]["mu"], 0.5);
  EXPECT_EQ(r.resolved["protocol"][0]["steps"], 20);
  EXPECT_EQ(r.title, "hello world");
  EXPECT_FALSE(r.output.vtk);
  EXPECT_EQ(parse(base(), {"/title=bare"}).title, "bare");  // a bare word is a string
  EXPECT_EQ(error_of(base(), {"/contact_laws/0/mu=-1"}), "/contact_laws/0/mu: must be >= 0, got -1");
  EXPECT_HAS(error_of(base(), {"/contact_laws/0/stiffness=3"}), "/contact_laws/0/stiffness: unknown key");
  EXPECT_HAS(error_of(base(), {"/nothing/here=3"}), "/nothing: unknown key");
  EXPECT_HAS(error_of(base(), {"/contact_laws/7/mu=3"}), "--set: index out of range");
  EXPECT_HAS(error_of(base(), {"mu=3"}), "expected /json/pointer=value");
}

TEST(Recipe, NonFiniteOrMalformedNumbersInTheParticleFileAreRefused) {
  const fs::path d = fixture_dir();
  for (const char* bad : {"0,nan,1,1,1", "0,1,1,1,inf", "0,1,1,1,1junk", "0,1,1,1"}) {
    std::ofstream(d / "bad_value.csv") << "id,x,y,z,diameter\n" << bad << "\n";
    json j = base();
    j["particles"]["file"] = "bad_value.csv";
    io::Recipe r = parse(j);
    System s;
    EXPECT_THROW(io::build_system(r, s, 1), io::RecipeError) << bad;
  }
}

TEST(Recipe, DegenerateOrHugeValuesAreRefusedWithTheirKey) {
  json j = base();
  j["particles"] = {{"count", 10}, {"diameter", {{"distribution", "lognormal"}, {"median", 1e-4}, {"sigma", 0.5},
                                                  {"min", 1e-4}, {"max", 1e-4}}}};
  j["protocol"] = json::array({{{"protocol", "dynamics"}, {"steps", 1}}});
  EXPECT_HAS(error_of(j), "/particles/diameter/max: must be > min");
  EXPECT_HAS(error_of(base(), {"/seed=1e30"}), "/seed: must be <= ");
  EXPECT_HAS(error_of(base(), {"/seed=18446744073709551615"}), "/seed: must be <= ");
  EXPECT_HAS(error_of(base(), {"/time_step=" + json({{"fraction", 0.9}, {"dt_max", 1e-3}}).dump()}),
             "/time_step/fraction: must be <= 0.5");
}

TEST(Recipe, ParticleFileErrorsNameTheLine) {
  const fs::path d = fixture_dir();
  std::ofstream(d / "broken.csv") << "id,x,y,z,diameter\n0,1,1,1,1\n1,2,2,two,1\n";
  json j = base();
  j["particles"]["file"] = "broken.csv";
  io::Recipe r = parse(j);
  System s;
  try {
    io::build_system(r, s, 1);
    FAIL();
  } catch (const io::RecipeError& e) {
    EXPECT_HAS(std::string(e.what()), "broken.csv:3: not a finite number: 'two'");
  }
}
