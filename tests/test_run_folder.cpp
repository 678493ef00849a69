// What a run folder guarantees (docs/run-folders.md): a damaged run.json or
// checkpoint is refused naming the file and the section (exit 2), an edited
// run.json is refused, one writer per folder, a stop request while a resume
// reads its checkpoint is kept, a stop between the checks of a run stepped
// by a budget checkpoints there, and a killed sweep's runs die with it, so a
// rerun does not write rows twice.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/run/recipe.hpp"
#include "wetdem/run/run.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {

#define EXPECT_HAS(text, piece) EXPECT_NE((text).find(piece), std::string::npos) << "output was:\n" << (text)

/// A finished lattice run in DIR/out (27 grains, linear + viscous).
fs::path finished_run(const std::string& name, int steps = 300) {
  const fs::path d = test::fresh_dir(name);
  test::write_lattice_grains(d);
  test::write_text(d / "recipe.json", test::lattice_recipe(R"({"protocol": "dynamics", "steps": )" +
                                                           std::to_string(steps) + R"(, "every": 50})"));
  const auto r = test::wetdem_cli("run " + (d / "recipe.json").string() + " --out " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 0) << r.output;
  return d;
}

/// Offset of the first data byte of a section of a checkpoint (format 1 or 2).
std::size_t section_data(const std::string& f, const std::string& name) {
  std::uint32_t format;
  std::memcpy(&format, f.data() + 8, 4);
  const std::size_t sum = format >= 2 ? 8 : 0;
  std::size_t pos = 8 + 4 + sum;
  while (pos < f.size()) {
    std::uint32_t n;
    std::uint64_t b;
    std::memcpy(&n, f.data() + pos, 4);
    const std::string here = f.substr(pos + 4, n);
    std::memcpy(&b, f.data() + pos + 4 + n, 8);
    if (here == name) return pos + 4 + n + 8;
    pos += 4 + n + 8 + b + sum;
  }
  ADD_FAILURE() << "no section " << name;
  return 0;
}

std::string bin() { return WETDEM_TEST_BINARY; }

/// Starts `wetdem ARGS...` in the background, its output into LOG; returns its pid.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    unsetenv("WETDEM_MODULE_PATH");
    if (!freopen(log.c_str(), "w", stderr)) _exit(126);
    std::vector<std::string> a = args;
    a.insert(a.begin(), bin());
    std::vector<char*> argv;
    for (auto& x : a) argv.push_back(x.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int exit_status(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// Waits up to 60 s for `ready`.
template <class F>
bool wait_for(F ready) {
  for (int k = 0; k < 6000; ++k) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST(RunFolder, UnreadableRunJsonIsRefusedNamingIt) {
  const fs::path d = finished_run("folder_runjson");
  const std::string out = (d / "out").string(), rj = (d / "out/run.json").string();
  const std::string text = test::read_text(d / "out/run.json");
  struct Case {
    const char* what;
    std::string content;
    const char* says;
  };
  const std::vector<Case> cases = {{"truncated", text.substr(0, text.size() / 2), "is not valid JSON (truncated or damaged?)"},
                                   {"zeroed", std::string(text.size(), '\0'), "is blank or zeroed"},
                                   {"empty", "", "is empty"},
                                   {"not an object", "[1, 2]", "holds no recipe"}};
  for (const auto& c : cases) {
    test::write_text(d / "out/run.json", c.content);
    const auto r = test::wetdem_cli("run --resume " + out + " -q");
    EXPECT_EQ(r.status, 2) << c.what << ":\n" << r.output;
    EXPECT_HAS(r.output, rj + " " + c.says);
  }
  fs::remove(d / "out/run.json");
  fs::create_directory(d / "out/run.json");
  const auto r = test::wetdem_cli("run --resume " + out + " -q");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, rj + " is not a file");
}

TEST(RunFolder, AFlippedBitInTheCheckpointIsRefusedNamingTheSection) {
  const fs::path d = finished_run("folder_flip");
  const std::string saved = test::read_text(d / "out/checkpoint.bin");
  for (const char* section : {"particles/wz", "particles/mass", "particles/vy", "meta"}) {
    std::string f = saved;
    f[section_data(f, section) + 3] ^= 0x04;
    test::write_text(d / "out/checkpoint.bin", f);
    const auto r = test::wetdem_cli("run --resume " + (d / "out").string() + " -q");
    EXPECT_EQ(r.status, 2) << section << ":\n" << r.output;
    EXPECT_HAS(r.output, "section " + std::string(section) + " is damaged (checksum mismatch)");
  }
  test::write_text(d / "out/checkpoint.bin", saved);
  const auto r = test::wetdem_cli("run --resume " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(RunFolder, ACraftedSectionSizeIsRefusedAtOnce) {
  const fs::path d = finished_run("folder_wrap");
  std::string f = test::read_text(d / "out/checkpoint.bin");
  const std::size_t at = section_data(f, "particles/sx") - 8;
  // pos + size wraps to the start of this section's record: a reader adding them reads it for ever
  const std::uint64_t wrap = 0 - std::uint64_t{4 + std::strlen("particles/sx") + 8};
  std::memcpy(&f[at], &wrap, 8);
  test::write_text(d / "out/checkpoint.bin", f);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = test::wetdem_cli("run --resume " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, "section particles/sx is truncated");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

TEST(RunFolder, AnEditedRunJsonIsRefused) {
  const fs::path d = finished_run("folder_edit");
  const fs::path rj = d / "out/run.json";
  const std::string saved = test::read_text(rj);
  auto j = nlohmann::json::parse(saved);
  ASSERT_EQ(j["contact_laws"][0]["mu"], 0.3);
  j["contact_laws"][0]["mu"] = 0.8;  // the stored identity is left as it was
  test::write_text(rj, j.dump(2) + "\n");
  auto r = test::wetdem_cli("run --resume " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, "was written by another recipe than " + rj.string() + " holds now");
  // Only the /wetdem block edited (it is not part of the recipe): resumes.
  j = nlohmann::json::parse(saved);
  j["wetdem"]["command"] = "edited";
  test::write_text(rj, j.dump(2) + "\n");
  r = test::wetdem_cli("run --resume " + (d / "out").string() + " -q");
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(RunFolder, OneWriterPerFolder) {
  const fs::path d = test::fresh_dir("folder_lock");
  test::write_lattice_grains(d);
  test::write_text(d / "recipe.json",
                   test::lattice_recipe(R"({"protocol": "dynamics", "steps": 100000000, "every": 1000000})"));
  const std::string out = (d / "out").string();
  const pid_t first = start({"run", (d / "recipe.json").string(), "--out", out, "-q"}, d / "first.log");
  ASSERT_TRUE(wait_for([&] { return fs::exists(d / "out/run.json"); })) << test::read_text(d / "first.log");
  const auto t0 = std::chrono::steady_clock::now();
  auto r = test::wetdem_cli("run --resume " + out + " -q");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, out + " is in use by another wetdem process (pid " + std::to_string(first) + ")");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0) << "refused at once";
  r = test::wetdem_cli("run " + (d / "recipe.json").string() + " --out " + out + " --overwrite -q");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_HAS(r.output, "is in use by another wetdem process");
  EXPECT_TRUE(fs::exists(d / "out/run.json")) << "the refused writer removed nothing";
  kill(first, SIGTERM);
  EXPECT_EQ(exit_status(first), 3) << test::read_text(d / "first.log");
  // The holder is gone: the lock is free again (the kernel released it).
  const pid_t second = start({"run", "--resume", out, "-q"}, d / "second.log");
  ASSERT_TRUE(wait_for([&] { return test::read_text(d / "out/log.txt").find("resumed from") != std::string::npos; }))
      << test::read_text(d / "second.log");
  kill(second, SIGTERM);
  EXPECT_EQ(exit_status(second), 3) << test::read_text(d / "second.log");
}

TEST(RunFolder, AStopRequestWhileAResumeReadsItsCheckpointIsKept) {
  const fs::path d = test::fresh_dir("folder_signal");
  test::write_lattice_grains(d);
  test::write_text(d / "recipe.json",
                   test::lattice_recipe(R"({"protocol": "dynamics", "steps": 100000000, "every": 1000000})"));
  const pid_t first = start({"run", (d / "recipe.json").string(), "--out", (d / "out").string(), "-q"}, d / "first.log");
  ASSERT_TRUE(wait_for([&] { return fs::exists(d / "out/run.json"); })) << test::read_text(d / "first.log");
  kill(first, SIGTERM);
  ASSERT_EQ(exit_status(first), 3) << test::read_text(d / "first.log");
  io::Run::Options o;
  o.quiet = true;
  std::unique_ptr<io::Run> run = io::Run::resume(d / "out", o);
  std::raise(SIGTERM);  // as if it arrived while the checkpoint was read
  EXPECT_EQ(run->execute(), 3);
  EXPECT_HAS(test::read_text(d / "out/log.txt"), "stopped on request");
}

// A stop request between two checks of a run driven by a step budget
// (Python's run.step(n)) stops it where the budget ends, with a checkpoint
// there; resumed, it goes on with the bits of a run that never stopped.
TEST(RunFolder, AStopBetweenTheChecksOfASteppedRunCheckpointsWhereItStands) {
  const fs::path d = test::fresh_dir("folder_step_stop");
  test::write_lattice_grains(d);
  nlohmann::json j = nlohmann::json::parse(
      test::lattice_recipe(R"({"protocol": "compress", "P_star_min": 0.01, "P_star_max": 0.1, "check_every": 1000})"));
  j["scales"] = {{"F0", 1.0}};
  test::write_text(d / "recipe.json", j.dump());
  io::Run::Options o;
  o.quiet = true;
  o.out = d / "ref";
  io::Run ref(io::load_recipe(d / "recipe.json", {}), o);
  ASSERT_EQ(ref.step(1700), 0);
  ASSERT_FALSE(ref.done());
  o.out = d / "cut";
  {
    io::Run cut(io::load_recipe(d / "recipe.json", {}), o);
    ASSERT_EQ(cut.step(700), 0);
    std::raise(SIGTERM);  // arrives while the run stands between two steps
    EXPECT_EQ(cut.step(5), 3);
    EXPECT_EQ(cut.system().step, 705) << "stopped where the budget ended (checks at 0, 1000, ...)";
  }
  std::unique_ptr<io::Run> res = io::Run::resume(d / "cut", o);
  ASSERT_EQ(res->system().step, 705);
  ASSERT_EQ(res->step(1700 - 705), 0);
  ref.write_checkpoint();
  res->write_checkpoint();
  const io::CheckpointReader a(d / "ref/checkpoint.bin"), b(d / "cut/checkpoint.bin");
  ASSERT_EQ(a.names(), b.names());
  for (const std::string& name : a.names()) {
    std::vector<char> x, y;
    a.get(name, x);
    b.get(name, y);
    if (name != "meta") {
      EXPECT_TRUE(x == y) << name;
    }
  }
  // the stages' states but for compress's wall-clock seconds of the level
  auto physics = [](nlohmann::json meta) {
    for (auto& rec : meta.at("stage_state")) {
      if (!rec.is_array()) continue;
      nlohmann::json kept = nlohmann::json::array();
      for (const auto& e : rec)
        if (e.at(0) != "level_wall") kept.push_back(e);
      rec = kept;
    }
    return meta;
  };
  const nlohmann::json ma = physics(a.get_json("meta")), mb = physics(b.get_json("meta"));
  EXPECT_EQ(ma.at("stage_state").at(0).size(), 10u);
  for (const char* k : {"loop", "stage", "stage_state", "integrator"}) EXPECT_EQ(ma.at(k), mb.at(k)) << k;
  EXPECT_HAS(test::read_text(d / "cut/log.txt"), "stopped on request at step 705");
}

// The issue's scenario at a small scale: `wetdem sweep -j 2 &`, kill -9 the
// sweep while both variants run, rerun it at once.  The first sweep's runs
// die with it, so the rerun resumes folders nobody else writes.
TEST(RunFolder, AKilledSweepsRunsDieWithItAndTheRerunWritesEveryRowOnce) {
  const fs::path d = test::fresh_dir("folder_sweep_kill");
  test::write_lattice_grains(d);
  const int steps = 300000, every = 10000;
  test::write_text(d / "recipe.json", test::lattice_recipe(R"({"protocol": "dynamics", "steps": )" +
                                                           std::to_string(steps) + R"(, "every": )" +
                                                           std::to_string(every) + "}"));
  {  // checkpoint often, so that the kill falls between checkpoints with rows written
    auto j = nlohmann::json::parse(test::read_text(d / "recipe.json"));
    j["output"]["checkpoint_minutes"] = 0.005;
    test::write_text(d / "recipe.json", j.dump(2));
  }
  test::write_text(d / "sweep.json",
                   R"({"recipe": "recipe.json", "grid": {"/contact_laws/0/mu": [0.1, 0.2]}, "table": "dynamics.csv"})");
  const std::vector<std::string> args = {"sweep", (d / "sweep.json").string(), "--out", (d / "out").string(), "-j", "2"};
  const pid_t sweep = start(args, d / "sweep1.log");
  const auto rows = [&](const char* v) {
    const std::string t = test::read_text(d / "out" / v / "dynamics.csv");
    return static_cast<int>(std::count(t.begin(), t.end(), '\n'));
  };
  ASSERT_TRUE(wait_for([&] { return rows("mu=0.1") >= 4 && rows("mu=0.2") >= 4; })) << test::read_text(d / "sweep1.log");
  ASSERT_LT(rows("mu=0.1"), 2 + steps / every) << "the variants ran too fast to be interrupted";
  const auto second = test::wetdem_cli("sweep " + (d / "sweep.json").string() + " --out " + (d / "out").string());
  EXPECT_EQ(second.status, 2) << second.output;  // one sweep per folder
  EXPECT_HAS(second.output, "is in use by another wetdem process (pid " + std::to_string(sweep) + ")");
  kill(sweep, SIGKILL);
  EXPECT_EQ(exit_status(sweep), 128 + SIGKILL);
  const pid_t rerun = start(args, d / "sweep2.log");
  EXPECT_EQ(exit_status(rerun), 0) << test::read_text(d / "sweep2.log");
  const std::string results = test::read_text(d / "out/results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 1 + 2 * (1 + steps / every)) << results;
  for (const char* v : {"mu=0.1", "mu=0.2"}) {
    const std::string t = test::read_text(d / "out" / v / "dynamics.csv");
    EXPECT_EQ(rows(v), 2 + steps / every) << v << ":\n" << t;
    long last = -1;  // steps strictly increase: no row written twice
    std::size_t p = t.find('\n') + 1;
    while (p < t.size()) {
      const long step = std::stol(t.substr(p, t.find(',', p) - p));
      EXPECT_GT(step, last) << v;
      last = step;
      p = t.find('\n', p) + 1;
    }
  }
}
