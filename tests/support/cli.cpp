#include "cli.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace wetdem::test {

CommandResult wetdem_cli(const std::string& args) {
  const std::string cmd = "env -u WETDEM_MODULE_PATH " + std::string(WETDEM_TEST_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::string out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("wetdem_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream f(file);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + file.string());
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_lattice_grains(const std::filesystem::path& dir) {
  std::string csv = "id,x,y,z,diameter\n";
  int id = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c)
        csv += std::to_string(id++) + "," + std::to_string(0.98 * a + 0.5) + "," + std::to_string(0.98 * b + 0.5) +
               "," + std::to_string(0.98 * c + 0.5) + ",1\n";
  write_text(dir / "grains.csv", csv);
}

std::string lattice_recipe(const std::string& protocol_json, double dt) {
  return R"({
  "title": "lattice test",
  "particles": {"file": "grains.csv", "density": 1.0},
  "cell": {"L": [2.94, 2.94, 2.94]},
  "contact_laws": [{"law": "linear", "K_N": 1000.0, "mu": 0.3}, {"law": "viscous", "zeta": 0.3}],
  "time_step": {"dt": )" + std::to_string(dt) + R"(},
  "neighbour": {"skin_over_a": 0.1},
  "output": {"vtk": false, "xyz": false},
  "protocol": [)" + protocol_json + R"(]
})";
}

}  // namespace wetdem::test
