// recipe_fuzz — mutations of every shipped recipe through `wetdem check`
// (sweep files through `wetdem sweep --dry-run`), from a fixed seed.
//
// Mutations: deleted keys, wrong types, extreme and non-finite numbers, deep
// nesting, bad UTF-8 (in values and keys), odd keys ("a/b", "a~b", NUL),
// truncation, flipped bytes, and --set overrides with bad pointers or values.
// For each case: exit 0 or 2, no signal, no run past --timeout seconds, every
// refusal naming a JSON pointer or the file and place, and every accepted
// recipe's resolved form (check's output) accepted and resolved unchanged.
// Failing cases are saved under --keep DIR with the command that failed.
//
//   recipe_fuzz --wetdem BIN --recipes DIR [--seed S] [--cases N]
//               [--budget SECONDS] [--timeout SECONDS] [--keep DIR]
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wetdem/random.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Result {
  int status = -1;     // exit status, -1 if killed by a signal
  int signal = 0;      // the signal, if any
  bool timed_out = false;
  double seconds = 0;
  std::string out, err;
};

/// Runs argv[0] with arguments, stdout and stderr captured, killed after `timeout` s.
Result run(const std::vector<std::string>& argv, double timeout) {
  Result r;
  int po[2], pe[2];
  if (pipe(po) != 0 || pipe(pe) != 0) throw std::runtime_error("pipe failed");
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(po[1], 1);
    dup2(pe[1], 2);
    close(po[0]);
    close(pe[0]);
    close(po[1]);
    close(pe[1]);
    unsetenv("WETDEM_MODULE_PATH");
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(po[1]);
  close(pe[1]);
  pollfd fds[2] = {{po[0], POLLIN, 0}, {pe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  char buf[65536];
  while (open_fds > 0) {
    const double left = timeout - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (left <= 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    if (poll(fds, 2, static_cast<int>(left * 1000) + 1) < 0) continue;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        if (sinks[k]->size() < (64u << 20)) sinks[k]->append(buf, static_cast<std::size_t>(n));
      } else {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int st = 0;
  waitpid(pid, &st, 0);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  return r;
}

std::string read_text(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& f, const std::string& text) {
  std::ofstream out(f, std::ios::binary);
  out << text;
}

std::string escape_pointer(const std::string& key) {
  std::string t;
  for (char c : key) t += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return t;
}

/// Every value's JSON pointer (the root excluded).
void pointers(const json& j, const std::string& at, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = at + "/" + escape_pointer(it.key());
      out.push_back(p);
      pointers(it.value(), p, out);
    }
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string p = at + "/" + std::to_string(k);
      out.push_back(p);
      pointers(j[k], p, out);
    }
  }
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(rng_.next() % n) : 0; }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }

  /// A mutated recipe: its text, and the --set arguments to add.
  struct Case {
    std::string text;
    std::vector<std::string> sets;
    std::string what;  // the mutations, for the log
  };

  Case mutate(const json& original, bool sets_allowed) {
    json j = original;
    raw_.clear();
    Case c;
    const std::size_t roll = below(20);
    const int n = roll < 12 ? 1 : roll < 17 ? 2 : 3;
    int text_level = -1;
    for (int m = 0; m < n; ++m) {
      std::vector<std::string> ptrs;
      pointers(j, "", ptrs);
      if (ptrs.empty()) ptrs.push_back("");
      const std::string p = pick(ptrs);
      const json::json_pointer jp(p);
      switch (below(11)) {
        case 0:  // delete a key or an element
          if (!p.empty()) {
            j[jp.parent_pointer()].is_object() ? (void)j[jp.parent_pointer()].erase(jp.back())
                                                : (void)j[jp.parent_pointer()].erase(std::stoul(jp.back()));
            c.what += " delete " + p;
          }
          break;
        case 1:  // a value of another type
          j[jp] = pick(std::vector<json>{"x", "", true, false, nullptr, json::array(), json::object(), 1, 0.5, -3,
                                          json::array({1, 2, 3}), json{{"k", 1}}});
          c.what += " type " + p;
          break;
        case 2: {  // an extreme number, written as text so that it may overflow
          const std::string num = pick(std::vector<std::string>{
              "0", "-0.0", "-1", "1e308", "-1e308", "5e-324", "1e-300", "1e19", "1e300", "9223372036854775807",
              "18446744073709551615", "-9223372036854775808", "123456789012345678901234567890", "1e309", "-1e309",
              "1e-400", "NaN", "Infinity", "-Infinity", "nan", "1.5", "100000000", "100000001", "2.5e-7", "1e-9",
              "1e9", "0.0000000001"});
          j[jp] = raw(num);
          c.what += " number " + p + "=" + num;
          break;
        }
        case 3: {  // deep nesting
          const std::size_t depth = pick(std::vector<std::size_t>{5, 31, 32, 33, 100, 10000, 100000});
          const bool arrays = below(2);
          std::string deep;
          if (arrays) deep = std::string(depth, '[') + "1" + std::string(depth, ']');
          else {
            for (std::size_t k = 0; k < depth; ++k) deep += "{\"a\":";
            deep += "1" + std::string(depth, '}');
          }
          j[jp] = raw(deep);
          c.what += " nest " + p + " depth " + std::to_string(depth);
          break;
        }
        case 4: {  // bad UTF-8 (or a NUL) in a string value or a key
          const std::string bad = pick(std::vector<std::string>{"\xff", "\xc3\x28", "\xed\xa0\x80", "\xf5\x80\x80\x80",
                                                                 "\xe2\x82", "\\u0000", "\\ud800", "\xc0\xaf"});
          if (below(2) || p.empty()) {
            j[jp] = raw("\"ab" + bad + "cd\"");
            c.what += " utf8-value " + p;
          } else {
            json& parent = j[jp.parent_pointer()];
            if (parent.is_object()) {
              parent[raw_key(bad)] = parent[jp.back()];
              c.what += " utf8-key " + p;
            }
          }
          break;
        }
        case 5: {  // an unknown key with an odd name
          json& obj = j[jp].is_object() ? j[jp] : j;
          const std::string key = pick(std::vector<std::string>{"a/b", "a~b", "~1", std::string("a\0b", 3), "",
                                                                 " ", "colour", "\xc3\xa9t\xc3\xa9"});
          obj[key] = 1;
          c.what += " key " + p + "/" + escape_pointer(key);
          break;
        }
        case 6:  // an override on the command line (recipes only)
          if (!sets_allowed) break;
          c.sets.push_back(random_set(ptrs));
          c.what += " --set " + c.sets.back();
          break;
        case 9:  // a mild change: a number scaled, a flag flipped (mostly still valid)
        case 10:
          if (j[jp].is_number()) {
            const double f = pick(std::vector<double>{0.5, 0.9, 1.1, 2.0, 10.0});
            const double x = j[jp].get<double>() * f;
            if (j[jp].is_number_integer() && std::abs(x) < 9e18) j[jp] = static_cast<long long>(x);
            else j[jp] = x;
          } else if (j[jp].is_boolean()) {
            j[jp] = !j[jp].get<bool>();
          }
          c.what += " mild " + p;
          break;
        case 7:  // truncation (applied to the text)
        case 8:  // a flipped byte (applied to the text)
          text_level = static_cast<int>(below(2));
          break;
      }
    }
    c.text = j.dump(below(2) ? 2 : -1);
    for (const auto& [token, text] : raw_) {  // place the raw texts
      const std::string quoted = json(token).dump();
      for (std::size_t at; (at = c.text.find(quoted)) != std::string::npos;) c.text.replace(at, quoted.size(), text);
    }
    if (text_level == 0 && !c.text.empty()) {
      const std::size_t cut = below(c.text.size());
      c.text.resize(cut);
      c.what += " truncate at " + std::to_string(cut);
    } else if (text_level == 1 && !c.text.empty()) {
      const std::size_t at = below(c.text.size());
      c.text[at] = static_cast<char>(c.text[at] ^ (1 << below(8)));
      c.what += " flip byte " + std::to_string(at);
    }
    return c;
  }

 private:
  /// A placeholder string replaced by `text` after dumping.
  json raw(const std::string& text) {
    const std::string token = "@@RAW" + std::to_string(raw_.size()) + "@@";
    raw_[token] = text;
    return token;
  }
  std::string raw_key(const std::string& bad) {
    const std::string token = "@@RAW" + std::to_string(raw_.size()) + "@@";
    raw_[token] = "\"k" + bad + "\"";
    return token;
  }

  std::string random_set(const std::vector<std::string>& ptrs) {
    switch (below(6)) {
      case 0:
        return pick(std::vector<std::string>{"/contact_laws/99999999999999999999/mu=1", "/protocol/01/phi0=0.3",
                                             "/protocol/-/protocol=x", "/contact_laws/-=1", "/a~2b=1", "/~=1",
                                             "/title/x=1", "/=1", "//=1", "/particles/count/0=1"});
      case 1:
        return pick(ptrs) + "=\xff";
      case 2:
        return pick(ptrs) + "=" + std::string(200, '[') + std::string(200, ']');
      case 3:
        return "/x\xc3\x28=1";
      case 4:
        return pick(ptrs) + "=" + pick(std::vector<std::string>{"1e309", "NaN", "-1", "0", "null", "{}", "[]", "\"\"",
                                                                 "true", "1e19", "word", "{\"a\":"});
      default:
        return pick(ptrs) + "=1";
    }
  }

  wetdem::Rng rng_;
  std::map<std::string, std::string> raw_;
};

/// A refusal names a JSON pointer, or the file and a place in it.
bool names_the_place(const std::string& err) {
  for (const char* prefix : {"wetdem: error in recipe: ", "wetdem: error in sweep: "}) {
    const auto at = err.find(prefix);
    if (at == std::string::npos) continue;
    const std::string m = err.substr(at + std::strlen(prefix));
    if (!m.empty() && m[0] == '/') return true;                                         // a pointer
    if (m.find(" at line ") != std::string::npos && m.find(", column ") != std::string::npos) return true;
    for (const char* file : {"recipe ", "sweep file ", "cannot read recipe "})  // the whole file
      if (m.compare(0, std::strlen(file), file) == 0) return true;
    if (m.compare(0, 6, "--set ") == 0) return true;                                    // the override itself
    if (m.compare(0, 9, "variant '") == 0 && m.find(": /") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> opt = {{"--seed", "1"},    {"--cases", "600"},
                                            {"--budget", "90"}, {"--timeout", "5"},
                                            {"--keep", ""},     {"--wetdem", ""},
                                            {"--recipes", ""}};
  for (int k = 1; k + 1 < argc; k += 2) {
    if (!opt.count(argv[k])) {
      std::cerr << "recipe_fuzz: unknown option " << argv[k] << "\n";
      return 2;
    }
    opt[argv[k]] = argv[k + 1];
  }
  if (opt["--wetdem"].empty() || opt["--recipes"].empty()) {
    std::cerr << "usage: recipe_fuzz --wetdem BIN --recipes DIR [--seed S] [--cases N] [--budget S] [--timeout S] "
                 "[--keep DIR]\n";
    return 2;
  }
  const std::string wetdem = opt["--wetdem"];
  const std::uint64_t seed = std::stoull(opt["--seed"]);
  const long cases = std::stol(opt["--cases"]);
  const double budget = std::stod(opt["--budget"]), timeout = std::stod(opt["--timeout"]);
  const fs::path work = fs::temp_directory_path() / ("wetdem_recipe_fuzz_" + std::to_string(getpid()));
  const fs::path keep = opt["--keep"].empty() ? work / "failures" : fs::path(opt["--keep"]);
  fs::create_directories(work);

  // The shipped recipes, sorted (the same order everywhere); sweep files get
  // their base recipe's path made absolute, so that they work from `work`.
  struct Seed {
    fs::path file;
    json j;
    bool sweep;
  };
  std::vector<Seed> seeds;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(opt["--recipes"]))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    json j = json::parse(read_text(f), nullptr, true, true);
    const bool sweep = j.contains("variants") || j.contains("grid") || j.contains("seeds");
    if (sweep && j.contains("recipe") && j["recipe"].is_string())
      j["recipe"] = fs::absolute(f.parent_path() / j["recipe"].get<std::string>()).lexically_normal().string();
    seeds.push_back({f, std::move(j), sweep});
  }
  if (seeds.empty()) {
    std::cerr << "recipe_fuzz: no recipes in " << opt["--recipes"] << "\n";
    return 2;
  }

  Mutator mut(seed);
  const auto t0 = std::chrono::steady_clock::now();
  long done = 0, accepted = 0, refused = 0, failures = 0, resolved_checked = 0;
  double slowest = 0;
  std::string slowest_what;
  auto fail = [&](long id, const std::string& why, const Mutator::Case& c, const std::vector<std::string>& args,
                  const Result& r) {
    ++failures;
    const fs::path d = keep / ("case_" + std::to_string(id));
    fs::create_directories(d);
    fs::copy_file(work / "case.json", d / "case.json", fs::copy_options::overwrite_existing);
    std::string cmd;
    for (const auto& a : args) cmd += "'" + a + "' ";
    write_text(d / "command.txt", cmd + "\n" + c.what + "\n--- stderr:\n" + r.err);
    std::cout << "FAIL case " << id << ": " << why << "\n  mutations:" << c.what << "\n  saved in " << d.string()
              << "\n  stderr: " << r.err.substr(0, 600) << "\n";
  };
  for (long id = 0; id < cases; ++id) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > budget) {
      std::cout << "recipe_fuzz: time budget of " << budget << " s reached after " << done << " cases\n";
      break;
    }
    const Seed& s = seeds[static_cast<std::size_t>(id) % seeds.size()];
    Mutator::Case c = mut.mutate(s.j, !s.sweep);
    c.what = " [" + s.file.filename().string() + "]" + c.what;
    write_text(work / "case.json", c.text);
    std::vector<std::string> args = {wetdem};
    if (s.sweep) args.insert(args.end(), {"sweep", (work / "case.json").string(), "--out",
                                          (work / "sweep_out").string(), "--dry-run"});
    else args.insert(args.end(), {"check", (work / "case.json").string()});
    for (const auto& set : c.sets) args.insert(args.end(), {"--set", set});
    const Result r = run(args, timeout);
    ++done;
    if (r.seconds > slowest) {
      slowest = r.seconds;
      slowest_what = c.what;
    }
    if (r.timed_out) {
      fail(id, "no answer within " + std::to_string(timeout) + " s", c, args, r);
      continue;
    }
    if (r.signal) {
      fail(id, "killed by signal " + std::to_string(r.signal) + " (" + strsignal(r.signal) + ")", c, args, r);
      continue;
    }
    if (r.status == 2) {
      ++refused;
      if (!names_the_place(r.err)) fail(id, "refused without a pointer or a place", c, args, r);
      continue;
    }
    if (r.status != 0) {
      fail(id, "exit status " + std::to_string(r.status) + " (expected 0 or 2)", c, args, r);
      continue;
    }
    ++accepted;
    if (s.sweep) continue;
    // The resolved recipe is itself accepted and resolves to itself.
    write_text(work / "resolved.json", r.out);
    const Result again = run({wetdem, "check", (work / "resolved.json").string()}, timeout);
    ++resolved_checked;
    if (again.status != 0 || again.out != r.out) {
      fail(id, again.status != 0 ? "its resolved form is refused (exit " + std::to_string(again.status) + ")"
                                 : "its resolved form resolves differently",
           c, args, again);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "recipe_fuzz: seed " << seed << ", " << seeds.size() << " shipped recipes, " << done
            << " mutated cases in " << std::round(seconds) << " s: " << refused << " refused (exit 2), " << accepted
            << " accepted (" << resolved_checked << " resolved forms checked again), " << failures
            << " failures; slowest case " << slowest << " s" << (slowest_what.empty() ? "" : " (" + slowest_what + ")")
            << "\n";
  std::error_code ec;
  fs::remove(work / "case.json", ec);
  fs::remove(work / "resolved.json", ec);
  if (failures == 0) fs::remove_all(work, ec);
  return failures == 0 ? 0 : 1;
}
