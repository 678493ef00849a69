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

}  // namespace wetdem::test
