// A run from another run's final state (/particles/from): a shear continued
// in a new folder from a compressed run gives the bits of one recipe that
// stacks both (the contacts' history, the cell and the integrator carried),
// and every refusal names its key.  A stage's own law parameters
// (/protocol/k/contact_laws) are those of such a continued run whose recipe
// has them throughout, and survive a resume inside the stage.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "cli.hpp"
#include "glass_packing.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/csv.hpp"
#include "wetdem/run/run.hpp"

using namespace wetdem;
using nlohmann::json;
namespace fs = std::filesystem;

#define EXPECT_HAS(text, piece) EXPECT_NE(std::string(text).find(piece), std::string::npos) << "message was: " << (text)

namespace {

using test::kA;
using test::kLoose;
using test::with;

json laws() {
  return json::array({{{"law", "hertz"}, {"E", 7e8}, {"nu", 0.3}},
                      {{"law", "mindlin"}, {"nu", 0.3}, {"mu", 0.3}},
                      {{"law", "viscous"}, {"zeta", 0.98}, {"zeta_roll", 1e-3}},
                      {{"law", "capillary_maugis"}, {"V_m", test::kVm}, {"gamma", test::kGamma}}});
}

json compress_stages() {
  return json::array({{{"protocol", "prepare_gas"}, {"phi0", 0.55}},
                      with(kLoose, {{"protocol", "compress"}, {"P_star_min", 1.0}, {"P_star_max", 1.0},
                                    {"unload", false}, {"state_files", false}})});
}

json shear_stage() {
  return with(kLoose, {{"protocol", "triaxial_shear"}, {"P_star", 1.0}, {"I", 0.02}, {"max_strain", 0.04},
                       {"every", 0.002}, {"state_files", false}});
}

json base_recipe() {
  return {{"seed", 5},
          {"particles",
           {{"count", 60}, {"diameter", {{"distribution", "uniform"}, {"min", 0.8 * kA}, {"max", 1.2 * kA}}},
            {"density", 2500}}},
          {"contact_laws", laws()},
          {"time_step", {{"fraction", 0.2}, {"dt_max", 1e-6}}},
          {"output", {{"vtk", false}, {"xyz", false}, {"plots", false}}}};
}

test::CommandResult run(const fs::path& recipe, const fs::path& out) {
  return test::wetdem_cli("run " + recipe.string() + " --out " + out.string() + " -q");
}

/// A fresh folder holding a.json and A, the compressed source (each test
/// its own: ctest runs the cases in parallel).
fs::path source(const std::string& name) {
  const fs::path dir = test::fresh_dir("run_from_" + name);
  json a = base_recipe();
  a["protocol"] = compress_stages();
  test::write_text(dir / "a.json", a.dump(2));
  const auto r = run(dir / "a.json", dir / "A");
  EXPECT_EQ(r.status, 0) << r.output;
  return dir;
}

/// A's checkpoint rewritten into the folder x (with A's run.json), its meta
/// and its System edited.
void rewrite_checkpoint(const fs::path& d, const fs::path& x, const std::function<void(json&)>& meta_edit,
                        const std::function<void(System&)>& system_edit) {
  fs::remove_all(x);
  fs::create_directories(x);
  fs::copy_file(d / "A/run.json", x / "run.json");
  io::CheckpointReader r(d / "A/checkpoint.bin");
  System s;
  io::build_system(io::load_recipe(d / "a.json"), s, 1);
  io::load_system(r, s);
  system_edit(s);
  json meta = r.get_json("meta");
  meta_edit(meta);
  io::CheckpointWriter w;
  w.put_json("meta", meta);
  io::save_system(w, s);
  w.commit(x / "checkpoint.bin");
}

/// A recipe B that shears the state of A (only what differs from A given).
json from_recipe(const fs::path& folder) {
  return {{"particles", {{"from", folder.string()}}},
          {"output", {{"vtk", false}, {"xyz", false}, {"plots", false}}},
          {"protocol", json::array({shear_stage()})}};
}

TEST(RunFrom, ShearOfACompressedRunIsTheStackedRecipeBitForBit) {
  const fs::path d = source("stacked");
  json c = base_recipe();
  c["protocol"] = compress_stages();
  c["protocol"].push_back(shear_stage());
  test::write_text(d / "c.json", c.dump(2));
  const auto rc = run(d / "c.json", d / "C");
  ASSERT_EQ(rc.status, 0) << rc.output;
  test::write_text(d / "b.json", from_recipe("A").dump(2));  // relative to the recipe's folder
  const auto rb = run(d / "b.json", d / "B");
  ASSERT_EQ(rb.status, 0) << rb.output;
  for (const char* f : {"triaxial.csv", "triaxial_summary.csv", "triaxial_forces.csv"}) {
    const std::string b = test::read_text(d / "B" / f);
    EXPECT_EQ(b, test::read_text(d / "C" / f)) << f;
    EXPECT_GT(std::count(b.begin(), b.end(), '\n'), 1) << f;
  }
  const std::string rows = test::read_text(d / "B/triaxial.csv");
  EXPECT_GE(std::count(rows.begin(), rows.end(), '\n'), 20) << rows;  // eps_a to 0.04 by 0.002
  // run.json records the source and its identity, and is itself a recipe that resumes
  const json rj = json::parse(test::read_text(d / "B/run.json"));
  const json a = json::parse(test::read_text(d / "A/run.json"));
  EXPECT_EQ(rj["particles"]["from"], (d / "A").lexically_normal().string());
  EXPECT_EQ(rj["wetdem"]["from"]["identity"], io::recipe_identity(a));
  EXPECT_EQ(rj["wetdem"]["from"]["identity"], a["wetdem"]["identity"]);
  EXPECT_EQ(rj["wetdem"]["from"]["stage_offset"], 2);
  EXPECT_EQ(rj["contact_laws"], a["contact_laws"]);  // what B left out is A's
  EXPECT_EQ(rj["scales"]["a"], a["wetdem"]["scales"]["a"]);
  const auto again = test::wetdem_cli("run --resume " + (d / "B").string() + " -q");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(test::read_text(d / "B/triaxial.csv"), test::read_text(d / "C/triaxial.csv"));
}

TEST(RunFrom, WithoutTheHistoryTheShearDiffers) {
  // the check above is strong: the same grains and cell with the contacts' history zeroed give other bits
  const fs::path d = source("history");
  json b = from_recipe(d / "A");
  b["protocol"][0]["max_strain"] = 0.01;
  test::write_text(d / "b.json", b.dump(2));
  const auto r1 = run(d / "b.json", d / "B");
  ASSERT_EQ(r1.status, 0) << r1.output;
  rewrite_checkpoint(d, d / "A0", [](json&) {}, [](System& s) {
    for (auto& col : s.contacts.history) std::fill(col.begin(), col.end(), 0.0);
  });
  b["particles"]["from"] = (d / "A0").string();
  test::write_text(d / "b0.json", b.dump(2));
  const auto r0 = run(d / "b0.json", d / "B0");
  ASSERT_EQ(r0.status, 0) << r0.output;
  EXPECT_NE(test::read_text(d / "B0/triaxial.csv"), test::read_text(d / "B/triaxial.csv"));
}

/// `wetdem check` of B with `edit` applied: status 2 and the message, which must name `key`.
void refused(const fs::path& d, const std::string& name, const std::function<void(json&)>& edit,
             const std::string& key, const std::string& why) {
  json b = from_recipe(d / "A");
  edit(b);
  test::write_text(d / (name + ".json"), b.dump(2));
  const auto r = test::wetdem_cli("check " + (d / (name + ".json")).string());
  EXPECT_EQ(r.status, 2) << name << ": " << r.output;
  EXPECT_NE(r.output.find(key + ": "), std::string::npos) << name << ": " << r.output;
  EXPECT_NE(r.output.find(why), std::string::npos) << name << ": " << r.output;
}

TEST(RunFrom, RefusalsNameTheKey) {
  const fs::path d = source("refusals");
  refused(d, "missing", [&](json& b) { b["particles"]["from"] = (d / "nowhere").string(); }, "/particles/from",
          "no such run folder");
  refused(d, "not_a_string", [](json& b) { b["particles"]["from"] = 3; }, "/particles/from", "must be a run folder");
  refused(d, "count", [](json& b) { b["particles"]["count"] = 60; }, "/particles/count", "conflicts with /particles/from");
  refused(d, "diameter", [](json& b) { b["particles"]["diameter"] = kA; }, "/particles/diameter",
          "conflicts with /particles/from");
  refused(d, "density", [](json& b) { b["particles"]["density"] = 2000; }, "/particles/density", "have the density 2500");
  refused(d, "cell_L", [](json& b) { b["cell"] = {{"L", {1e-3, 1e-3, 1e-3}}}; }, "/cell/L", "the cell is the checkpoint's");
  refused(d, "laws", [](json& b) { b["contact_laws"] = json::array({laws()[0], laws()[2]}); }, "/contact_laws/1/law",
          "the same laws in the same order");
  refused(d, "fewer_laws", [](json& b) { b["contact_laws"] = json::array({laws()[0], laws()[1], laws()[2]}); },
          "/contact_laws", "the same laws in the same order");

  // a folder that is not a run, a damaged checkpoint, an unfinished run, another run format
  fs::create_directories(d / "empty");
  refused(d, "no_run_json", [&](json& b) { b["particles"]["from"] = (d / "empty").string(); }, "/particles/from",
          "not a wetdem run folder");
  const auto copy = [&](const std::string& name) {
    fs::remove_all(d / name);
    fs::create_directories(d / name);
    for (const char* f : {"run.json", "checkpoint.bin"}) fs::copy_file(d / "A" / f, d / name / f);
    return d / name;
  };
  {
    const fs::path x = copy("damaged");
    std::string bytes = test::read_text(x / "checkpoint.bin");
    bytes[bytes.size() / 2] ^= 0x5a;
    std::ofstream(x / "checkpoint.bin", std::ios::binary) << bytes;
    refused(d, "damaged", [&](json& b) { b["particles"]["from"] = x.string(); }, "/particles/from", "checksum");
  }
  {
    const fs::path x = copy("no_checkpoint");
    fs::remove(x / "checkpoint.bin");
    refused(d, "no_checkpoint", [&](json& b) { b["particles"]["from"] = x.string(); }, "/particles/from",
            "has no checkpoint.bin");
  }
  const auto rewrite_meta = [&](const std::string& name, const std::function<void(json&)>& edit) {
    rewrite_checkpoint(d, d / name, edit, [](System&) {});
    return d / name;
  };
  {
    const fs::path x = rewrite_meta("unfinished", [](json& m) { m["stage"] = 1; });
    refused(d, "unfinished", [&](json& b) { b["particles"]["from"] = x.string(); }, "/particles/from",
            "has not finished (its checkpoint is in stage 1 of 2)");
  }
  {
    const fs::path x = rewrite_meta("old_format", [](json& m) { m["run_format"] = 1; });
    refused(d, "old_format", [&](json& b) { b["particles"]["from"] = x.string(); }, "/particles/from", "run format 1");
  }
  {
    const fs::path x = copy("edited");
    json rj = json::parse(test::read_text(x / "run.json"));
    rj["title"] = "edited";
    test::write_text(x / "run.json", rj.dump(2));
    refused(d, "edited", [&](json& b) { b["particles"]["from"] = x.string(); }, "/particles/from",
            "written by another recipe");
  }
}

/// C: A's compression, then the shear with the stage's zeta_roll.
json stacked_with_stage_laws() {
  json c = base_recipe();
  c["protocol"] = compress_stages();
  json shear = shear_stage();
  shear["contact_laws"] = {{"viscous", {{"zeta_roll", 0.05}}}};
  c["protocol"].push_back(shear);
  return c;
}

TEST(StageLaws, AStagesParametersAreThoseOfARunContinuedWithThemBitForBit) {
  const fs::path d = source("stage_laws");
  test::write_text(d / "c.json", stacked_with_stage_laws().dump(2));
  const auto rc = run(d / "c.json", d / "C");
  ASSERT_EQ(rc.status, 0) << rc.output;
  json b = from_recipe("A");  // A's state sheared by a recipe with zeta_roll = 0.05 in every stage
  b["contact_laws"] = laws();
  b["contact_laws"][2]["zeta_roll"] = 0.05;
  test::write_text(d / "b.json", b.dump(2));
  const auto rb = run(d / "b.json", d / "B");
  ASSERT_EQ(rb.status, 0) << rb.output;
  test::write_text(d / "b0.json", from_recipe("A").dump(2));  // the recipe's zeta_roll = 1e-3
  const auto r0 = run(d / "b0.json", d / "B0");
  ASSERT_EQ(r0.status, 0) << r0.output;
  for (const char* f : {"triaxial.csv", "triaxial_forces.csv"}) {
    EXPECT_EQ(test::read_text(d / "C" / f), test::read_text(d / "B" / f)) << f;
    EXPECT_NE(test::read_text(d / "C" / f), test::read_text(d / "B0" / f)) << f << ": the stage's parameter acts";
  }
  // the compression before it ran with the recipe's parameters (the same rows but for the wall-clock seconds)
  const auto physics = [](const fs::path& f) {
    const io::CsvData t = io::read_csv(f);
    std::string rows;
    for (const auto& row : t.rows)
      for (std::size_t c = 0; c < row.size(); ++c) rows += (t.header.at(c) == "wall_s" ? "" : row[c]) + ",";
    return rows;
  };
  EXPECT_EQ(physics(d / "C/curve.csv"), physics(d / "A/curve.csv"));
  EXPECT_GT(physics(d / "A/curve.csv").size(), 100u);
  const json rj = json::parse(test::read_text(d / "C/run.json"));
  EXPECT_EQ(rj["protocol"][2]["contact_laws"], stacked_with_stage_laws()["protocol"][2]["contact_laws"]);
  EXPECT_EQ(rj["contact_laws"][2]["zeta_roll"], 1e-3);
  const std::string log = test::read_text(d / "C/log.txt");
  EXPECT_HAS(log, "stage 2: triaxial_shear, with the laws' parameters {\"viscous\":{\"zeta_roll\":0.05}}");
  EXPECT_HAS(log, "stage 1: compress\n");
}

TEST(StageLaws, AResumeInsideTheStageKeepsItsParameters) {
  const fs::path d = test::fresh_dir("stage_laws_resume");
  test::write_text(d / "c.json", stacked_with_stage_laws().dump(2));
  const auto rc = run(d / "c.json", d / "C");
  ASSERT_EQ(rc.status, 0) << rc.output;
  io::Run::Options o;
  o.quiet = true;
  o.out = d / "cut";
  {
    io::Run cut(io::load_recipe(d / "c.json"), o);
    ASSERT_EQ(cut.stage(), 0);
    ASSERT_EQ(cut.stage(), 0);  // prepared and compressed: the shear is next
    ASSERT_EQ(cut.step(300), 0);
    ASSERT_EQ(cut.stage_index(), 2u);
    std::raise(SIGTERM);
    EXPECT_EQ(cut.step(5), 3);
  }
  std::unique_ptr<io::Run> res = io::Run::resume(d / "cut", o);
  ASSERT_EQ(res->execute(), 0);
  EXPECT_EQ(test::read_text(d / "cut/triaxial.csv"), test::read_text(d / "C/triaxial.csv"));
}

/// The message of parse_recipe's refusal of the stacked recipe with `edit`, which must name `key`.
std::string stage_refusal(const std::function<void(json&)>& edit, const std::string& key) {
  json c = stacked_with_stage_laws();
  edit(c["protocol"][2]);
  try {
    io::parse_recipe(c, fs::current_path());
  } catch (const io::RecipeError& e) {
    EXPECT_EQ(e.pointer(), key) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << c["protocol"][2].dump();
  return "";
}

TEST(StageLaws, RefusalsNameTheStagesKey) {
  const std::string at = "/protocol/2/contact_laws";
  EXPECT_HAS(stage_refusal([](json& s) { s["contact_laws"] = 3; }, at), "must be an object");
  EXPECT_HAS(stage_refusal([](json& s) { s["contact_laws"] = {{"viscos", {{"zeta_roll", 0.1}}}}; }, at + "/viscos"),
             "no law 'viscos' in /contact_laws [hertz, mindlin, viscous, capillary_maugis]");
  EXPECT_HAS(stage_refusal([](json& s) { s["contact_laws"] = {{"viscous", json::object()}}; }, at + "/viscous"),
             "must be an object of the law's parameters");
  stage_refusal([](json& s) { s["contact_laws"] = {{"viscous", {{"zeta_rol", 0.1}}}}; }, at + "/viscous/zeta_rol");
  stage_refusal([](json& s) { s["contact_laws"] = {{"viscous", {{"zeta_roll", -1}}}}; }, at + "/viscous/zeta_roll");
  EXPECT_HAS(stage_refusal([](json& s) { s["contact_laws"] = {{"viscous", {{"law", "hertz"}}}}; }, at + "/viscous/law"),
             "not the law");
  EXPECT_HAS(stage_refusal([](json& s) { s["contact_laws"] = {{"capillary_maugis", {{"gamma", 0.05}}}}; },
                           at + "/capillary_maugis"),
             "reduced units");
  stage_refusal([](json& s) { s["contact_lawz"] = json::object(); }, "/protocol/2/contact_lawz");
  // two laws of one name: the stage cannot say which
  json c = stacked_with_stage_laws();
  c["contact_laws"].push_back({{"law", "viscous"}, {"zeta", 0.1}});
  try {
    io::parse_recipe(c, fs::current_path());
    ADD_FAILURE() << "accepted two viscous laws and a stage naming one";
  } catch (const io::RecipeError& e) {
    EXPECT_EQ(e.pointer(), at + "/viscous");
    EXPECT_HAS(std::string(e.what()), "cannot say which");
  }
}

}  // namespace
