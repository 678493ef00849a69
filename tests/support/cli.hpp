// Running the `wetdem` binary from tests.
#pragma once
#include <filesystem>
#include <string>

namespace wetdem::test {

struct CommandResult {
  int status;          ///< exit status (-1 if it did not exit normally)
  std::string output;  ///< stdout and stderr
};

/// Runs `wetdem ARGS` (shell syntax) with WETDEM_MODULE_PATH unset.
CommandResult wetdem_cli(const std::string& args);
/// A fresh empty folder under the temporary directory.
std::filesystem::path fresh_dir(const std::string& name);
/// Writes a text file.
void write_text(const std::filesystem::path& file, const std::string& text);
std::string read_text(const std::filesystem::path& file);

/// Writes DIR/grains.csv: 27 grains of diameter 1 on a cubic lattice of
/// spacing 0.98 (every neighbour pair overlaps by 0.02) in a cell of edge 2.94.
void write_lattice_grains(const std::filesystem::path& dir);
/// A fast recipe on those grains: linear + viscous, `protocol` as given.
std::string lattice_recipe(const std::string& protocol_json, double dt = 1e-3);

}  // namespace wetdem::test
