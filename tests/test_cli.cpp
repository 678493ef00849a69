// The wetdem command line: exit statuses, messages, run.json, refusal to
// overwrite, blow-up handling, `check` and `modules`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "test_support.hpp"

using namespace wetdem::test;
namespace fs = std::filesystem;

namespace {

#define EXPECT_HAS(text, piece) EXPECT_NE((text).find(piece), std::string::npos) << "output was:\n" << (text)

/// A folder with grains.csv (27 grains, touching neighbours) and recipe.json.
fs::path recipe_dir(const std::string& name, const std::string& extra_protocol_json = "", double dt = 1e-3) {
  const fs::path d = fresh_dir(name);
  write_lattice_grains(d);
  write_text(d / "recipe.json",
             lattice_recipe(R"({"protocol": "dynamics", "steps": 300, "every": 50)" + extra_protocol_json + "}", dt));
  return d;
}

}  // namespace

TEST(Cli, VersionAndHelp) {
  auto r = wetdem_cli("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_HAS(r.output, "wetdem ");
  EXPECT_HAS(r.output, "module ABI");
  r = wetdem_cli("run --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_HAS(r.output, "--resume");
  r = wetdem_cli("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "unknown command 'frobnicate'");
  r = wetdem_cli("run --no-such-option");
  EXPECT_EQ(r.status, 2);
}

TEST(Cli, RunWritesResultsAndResolvedRecipe) {
  const fs::path d = recipe_dir("cli_run");
  const auto r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string() +
                            " --set /protocol/0/steps=200 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto run = nlohmann::json::parse(read_text(d / "out/run.json"));
  EXPECT_EQ(run["protocol"][0]["steps"], 200);          // the override
  EXPECT_EQ(run["contact_laws"][0]["K_T_over_K_N"], 1.0);  // a default, filled in
  EXPECT_TRUE(run["wetdem"].contains("version"));
  EXPECT_TRUE(run["wetdem"].contains("git_revision"));
  EXPECT_EQ(run["wetdem"]["modules"][0]["name"], "linear");
  const std::string csv = read_text(d / "out/dynamics.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 5);  // header, steps 0..200 every 50
  EXPECT_TRUE(fs::exists(d / "out/checkpoint.bin"));
  // run.json is itself a valid recipe
  const auto again = wetdem_cli("check " + (d / "out/run.json").string());
  EXPECT_EQ(again.status, 0) << again.output;
}

TEST(Cli, NonEmptyOutputFolderIsRefusedAndLeftIntact) {
  const fs::path d = recipe_dir("cli_nonempty");
  fs::create_directories(d / "out");
  write_text(d / "out/precious.txt", "do not touch");
  auto r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "is not empty");
  EXPECT_EQ(read_text(d / "out/precious.txt"), "do not touch");
  EXPECT_FALSE(fs::exists(d / "out/run.json"));
  r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string() + " --overwrite -q");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_text(d / "out/precious.txt"), "do not touch");
}

TEST(Cli, OverwriteRemovesThePreviousRunAndResumeRefusesAForeignCheckpoint) {
  const fs::path d = recipe_dir("cli_overwrite");
  const std::string out = (d / "out").string();
  auto r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + out + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  write_text(d / "out/notes.txt", "mine");
  // Another recipe into the same folder: the old checkpoint and tables go, other files stay.
  r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + out +
                 " --overwrite -q --set /protocol/0/steps=100 --set /protocol/0/output=other.csv");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(d / "out/dynamics.csv"));
  EXPECT_TRUE(fs::exists(d / "out/other.csv"));
  EXPECT_EQ(read_text(d / "out/notes.txt"), "mine");
  // A checkpoint that belongs to another recipe is refused on resume.
  fs::copy_file(d / "out/checkpoint.bin", d / "saved.bin");
  r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + out + " --overwrite -q");
  ASSERT_EQ(r.status, 0) << r.output;
  fs::copy_file(d / "saved.bin", d / "out/checkpoint.bin", fs::copy_options::overwrite_existing);
  r = wetdem_cli("run --resume " + out + " -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "was written by another recipe");
  r = wetdem_cli("run --resume " + out + " --out elsewhere");
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "give no RECIPE, --out");
}

TEST(Cli, BadRecipeExitsWithStatus2AndThePointer) {
  const fs::path d = recipe_dir("cli_bad");
  auto r = wetdem_cli("check " + (d / "recipe.json").string() + " --set /contact_laws/0/mu=-0.3");
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "/contact_laws/0/mu: must be >= 0, got -0.3");
  r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string() +
                 " --set /contact_laws/1/zeta=-1");
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "/contact_laws/1/zeta: must be >= 0, got -1");
  EXPECT_FALSE(fs::exists(d / "out")) << "nothing is written for a bad recipe";
  write_text(d / "broken.json", "{ \"particles\": ");
  r = wetdem_cli("check " + (d / "broken.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "is not valid JSON");
  r = wetdem_cli("check " + (d / "missing.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_HAS(r.output, "cannot read recipe");
}

TEST(Cli, StageThatCannotWorkWithTheScalesIsRefusedByCheckAndRun) {
  // compress needs F0 for P*; the lattice recipe has no capillary law.
  const fs::path d = fresh_dir("cli_noF0");
  write_lattice_grains(d);
  write_text(d / "recipe.json", lattice_recipe(R"({"protocol": "compress", "P_star_min": 1, "P_star_max": 1})"));
  auto r = wetdem_cli("check " + (d / "recipe.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, "/protocol/0/P_star_min: P* = a^2 P / F0 needs F0");
  r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, "/protocol/0/P_star_min: P* = a^2 P / F0 needs F0");
  EXPECT_FALSE(fs::exists(d / "out")) << "refused before the output folder is made";
}

TEST(Cli, BlowUpStopsWithStatus1NamingTheTimeStepAndKeepsOutputs) {
  // dt = 0.2 s against sqrt(m*/K_N) ≈ 0.016 s: the overlaps explode.
  const fs::path d = recipe_dir("cli_blowup", "", 0.2);
  const auto r = wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_HAS(r.output, "blew up");
  EXPECT_HAS(r.output, "time step");
  EXPECT_TRUE(fs::exists(d / "out/run.json"));
  EXPECT_TRUE(fs::exists(d / "out/log.txt"));
  EXPECT_GE(read_text(d / "out/dynamics.csv").size(), 10u) << "rows written before the blow-up stay";
}

TEST(Cli, ModulesListsLawsWithParametersAndUnits) {
  const auto r = wetdem_cli("modules");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_HAS(r.output, "contact_law linear");
  EXPECT_HAS(r.output, "K_N");
  EXPECT_HAS(r.output, "N/m");
  EXPECT_HAS(r.output, "protocol dynamics");
  EXPECT_HAS(r.output, "integrator velocity_verlet");
}

// Every recipe and sweep file shipped in recipes/ is valid as it stands: the
// recipes pass `check` (every key, range and module), the sweeps expand with
// every variant validated (`sweep --dry-run`).  A key renamed in the code, or a
// pinned override that no longer applies, fails here instead of in a user's run.
TEST(Cli, EveryShippedRecipeAndSweepIsValid) {
  const fs::path root = fs::path(WETDEM_TEST_SOURCE_DIR) / "recipes";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int recipes = 0, sweeps = 0;
  const fs::path out = fresh_dir("cli_shipped_recipes") / "dry";
  for (const fs::path& f : files) {
    const nlohmann::json j = nlohmann::json::parse(read_text(f));
    if (j.contains("recipe")) {
      const auto r = wetdem_cli("sweep " + f.string() + " --out " + out.string() + " --dry-run");
      EXPECT_EQ(r.status, 0) << f << ":\n" << r.output;
      EXPECT_HAS(r.output, "variants of");
      EXPECT_FALSE(fs::exists(out)) << "a dry run writes nothing";
      ++sweeps;
    } else {
      const auto r = wetdem_cli("check " + f.string());
      EXPECT_EQ(r.status, 0) << f << ":\n" << r.output;
      ++recipes;
    }
  }
  std::printf("[cli] %d recipes and %d sweep files checked\n", recipes, sweeps);
  EXPECT_GE(recipes, 25);
  EXPECT_GE(sweeps, 15);
}
