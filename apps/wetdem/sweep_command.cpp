// `wetdem sweep SWEEP.json --out DIR -j K`: runs the variants of a sweep K at a
// time, each as its own `wetdem run` process in DIR/<variant>, resumes an
// interrupted sweep (finished variants are marked DIR/<variant>/DONE and not
// redone; unfinished ones continue from their checkpoint), and gathers one
// table of all results in DIR/results.csv.  DIR/status.csv tells what ran.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <boost/program_options.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/io/json_check.hpp"
#include "wetdem/io/sweep.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace wetdem::cli {

namespace {

std::atomic<int> g_stop{0};
extern "C" void on_sweep_signal(int sig) { g_stop = sig; }

struct Job {
  std::string name;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point start;
};

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("wetdem") : p.string();
}

/// Starts `wetdem run` for one variant; its terminal output goes to DIR/logs/<name>.txt.
pid_t launch(const io::Sweep& s, const io::SweepVariant& v, const fs::path& dir, int threads) {
  const fs::path run_dir = dir / v.name;
  // A run left by a killed sweep may still be checkpointing: let it finish.
  for (int k = 0; k < 600 && io::FolderLock::holder(run_dir) != 0; ++k) {
    if (k == 0) std::cerr << "sweep: waiting for " << v.name << ": its folder is still in use\n";
    usleep(100000);
  }
  const bool resume = fs::exists(run_dir / "run.json");
  std::vector<std::string> args = {self_exe(), "run"};
  if (resume) {
    args.insert(args.end(), {"--resume", run_dir.string()});
  } else {
    args.insert(args.end(), {s.recipe.string(), "--out", run_dir.string()});
    if (fs::exists(run_dir)) args.push_back("--overwrite");  // our own folder, left empty by a failed start
    for (const auto& o : v.overrides) args.insert(args.end(), {"--set", o});
  }
  args.insert(args.end(), {"--threads", std::to_string(threads)});
  const fs::path log = dir / "logs" / (v.name + ".txt");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    // The run dies with the sweep (SIGTERM: it checkpoints and stops), even on kill -9.
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(3);
    FILE* f = std::fopen(log.c_str(), "a");
    if (f) {
      dup2(fileno(f), STDOUT_FILENO);
      dup2(fileno(f), STDERR_FILENO);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

void write_status(const fs::path& dir, const io::Sweep& s, const std::map<std::string, std::string>& status,
                  const std::map<std::string, double>& wall) {
  std::string out = "variant,status,wall_s\n";
  for (const auto& v : s.variants) {
    const auto st = status.count(v.name) ? status.at(v.name) : "pending";
    out += "\"" + v.name + "\"," + st + "," + (wall.count(v.name) ? io::fmt(wall.at(v.name)) : "") + "\n";
  }
  io::write_file_atomic(dir / "status.csv", out);
}

}  // namespace

int cmd_sweep(const std::vector<std::string>& args) {
  po::options_description opts("wetdem sweep options");
  opts.add_options()("sweep", po::value<std::string>(), "sweep file (JSON)")(
      "out,o", po::value<std::string>(), "output folder (a new one, or the folder of the sweep to resume)")(
      "jobs,j", po::value<int>()->default_value(1), "variants run at the same time")(
      "threads", po::value<int>()->default_value(1), "threads of each run")(
      "dry-run", "list the variants and their overrides, run nothing")(
      "retry-failed", "start failed variants afresh (their folders are removed)")("help,h", "this help");
  po::positional_options_description pos;
  pos.add("sweep", 1);
  po::variables_map vm;
  const char* usage = "usage: wetdem sweep SWEEP.json --out DIR [-j K] [--threads T] [--dry-run] [--retry-failed]";
  try {
    po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "wetdem: " << e.what() << "\n\n" << usage << "\n" << opts;
    return 2;
  }
  if (vm.count("help")) {
    std::cout << usage << "\n\n" << opts;
    return 0;
  }
  io::Sweep s;
  try {
    if (!vm.count("sweep")) throw io::RecipeError("", "no sweep file given");
    s = io::load_sweep(vm["sweep"].as<std::string>());
  } catch (const std::exception& e) {
    std::cerr << "wetdem: error in sweep: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("dry-run")) {
    for (const auto& v : s.variants) {
      std::cout << v.name << "\n";
      for (const auto& o : v.overrides) std::cout << "    --set " << o << "\n";
    }
    std::cout << s.variants.size() << " variants of " << s.recipe.string() << "\n";
    return 0;
  }
  if (!vm.count("out")) {
    std::cerr << "wetdem: no output folder given (--out DIR)\n";
    return 2;
  }
  const int jobs = std::max(1, vm["jobs"].as<int>()), threads = std::max(1, vm["threads"].as<int>());
  const fs::path dir = vm["out"].as<std::string>();
  // The folder is new, or holds this very sweep (resume).
  nlohmann::json record = {{"sweep_file", s.file.string()}, {"recipe", s.recipe.string()}, {"table", s.table}};
  for (const auto& v : s.variants) record["variants"][v.name] = {{"set", v.overrides}, {"recipe", v.identity}};
  const std::string record_text = record.dump(2) + "\n";
  std::error_code ec;
  if (fs::exists(dir / "sweep.json")) {
    if (io::read_file(dir / "sweep.json") != record_text) {
      std::cerr << "wetdem: " << dir.string()
                << " holds another sweep, or the base recipe changed since (its sweep.json differs): choose another "
                   "--out\n";
      return 2;
    }
    std::cerr << "sweep: resuming " << dir.string() << "\n";
  } else if (fs::exists(dir) && !io::empty_but_lock(dir)) {
    std::cerr << "wetdem: output folder " << dir.string() << " is not empty and holds no sweep\n";
    return 2;
  }
  fs::create_directories(dir);
  std::unique_ptr<io::FolderLock> lock;  // one sweep per folder
  try {
    lock = std::make_unique<io::FolderLock>(dir);
  } catch (const io::FolderInUse& e) {
    std::cerr << "wetdem: " << e.what() << "\n";
    return 2;
  }
  fs::create_directories(dir / "logs");
  io::write_file_atomic(dir / "sweep.json", record_text);

  std::map<std::string, std::string> status;
  std::map<std::string, double> wall;
  std::vector<const io::SweepVariant*> queue;
  std::map<std::string, std::string> previous;  // status.csv of the last invocation
  if (fs::exists(dir / "status.csv")) {
    std::stringstream in(io::read_file(dir / "status.csv"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto q = line.rfind("\",");
      if (line.size() < 3 || line[0] != '"' || q == std::string::npos) continue;
      const std::string name = line.substr(1, q - 1);
      const auto c = line.find(',', q + 2);
      previous[name] = line.substr(q + 2, c - q - 2);
      // wall_s adds up over the invocations that ran the variant
      if (c != std::string::npos && c + 1 < line.size()) {
        try {
          wall[name] = std::stod(line.substr(c + 1));
        } catch (const std::exception&) {
        }
      }
    }
  }
  for (const auto& v : s.variants) {
    if (!fs::exists(dir / v.name / "run.json")) wall.erase(v.name);  // starts afresh
    if (fs::exists(dir / v.name / "DONE")) {
      status[v.name] = "done";
      continue;
    }
    if (vm.count("retry-failed") && previous[v.name].rfind("failed", 0) == 0) {
      std::cerr << "sweep: retrying " << v.name << " from the start\n";
      fs::remove_all(dir / v.name, ec);
      wall.erase(v.name);
    } else if (previous[v.name].rfind("failed", 0) == 0) {
      status[v.name] = previous[v.name];  // stays marked until it is launched again
    }
    queue.push_back(&v);
  }
  std::cerr << "sweep: " << s.variants.size() << " variants, " << s.variants.size() - queue.size()
            << " already done, running " << jobs << " at a time\n";
  g_stop = 0;
  struct sigaction on_stop {}, old_int{}, old_term{};
  on_stop.sa_handler = on_sweep_signal;
  sigemptyset(&on_stop.sa_mask);
  sigaction(SIGINT, &on_stop, &old_int);
  sigaction(SIGTERM, &on_stop, &old_term);
  std::vector<Job> running;
  std::size_t next = 0;
  bool forwarded = false;
  while (next < queue.size() || !running.empty()) {
    while (!g_stop && next < queue.size() && static_cast<int>(running.size()) < jobs) {
      const auto& v = *queue[next++];
      running.push_back({v.name, launch(s, v, dir, threads), std::chrono::steady_clock::now()});
      status[v.name] = "running";
      std::cerr << "sweep: started " << v.name << "\n";
      write_status(dir, s, status, wall);
    }
    if (g_stop && !forwarded) {  // ask every run to checkpoint and stop
      for (const auto& j : running) kill(j.pid, SIGTERM);
      forwarded = true;
    }
    // Poll, so that a stop request reaches the runs at once, whenever it
    // arrives (a blocking wait would sleep until the next run ends).
    int st = 0;
    const pid_t pid = waitpid(-1, &st, WNOHANG);
    if (pid == 0) {
      usleep(100000);
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (auto it = running.begin(); it != running.end(); ++it) {
      if (it->pid != pid) continue;
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->start).count();
      wall[it->name] += secs;
      const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      if (code == 0) {
        std::ofstream(dir / it->name / "DONE") << "finished\n";
        status[it->name] = "done";
      } else if (code == 3) {
        status[it->name] = "stopped";
      } else {
        status[it->name] = "failed(" + std::to_string(code) + ")";
      }
      std::size_t done = 0;
      for (const auto& [n, x] : status) done += x == "done";
      std::cerr << "sweep: " << it->name << " " << status[it->name] << " after " << io::fmt(secs) << " s ["
                << done << "/" << s.variants.size() << " done]\n";
      running.erase(it);
      break;
    }
    write_status(dir, s, status, wall);
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  const std::size_t n = io::gather_results(s, dir, dir / "results.csv");
  std::cerr << "sweep: " << n << " variants gathered in " << (dir / "results.csv").string() << "\n";
  if (g_stop) {
    std::cerr << "sweep: stopped on request; run the same command again to resume\n";
    return 3;
  }
  for (const auto& [name, x] : status)
    if (x != "done") {
      std::cerr << "sweep: some variants failed (see " << (dir / "status.csv").string() << " and logs/)\n";
      return 1;
    }
  return 0;
}

}  // namespace wetdem::cli
