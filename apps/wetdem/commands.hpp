// The `wetdem` subcommands.  Each returns the process exit status:
// 0 success, 1 failure at run time, 2 bad input (3: stopped on request).
#pragma once
#include <string>
#include <vector>

namespace wetdem::cli {

int cmd_run(const std::vector<std::string>& args, const std::string& command_line);
int cmd_check(const std::vector<std::string>& args);
int cmd_modules(const std::vector<std::string>& args);
int cmd_sweep(const std::vector<std::string>& args);

}  // namespace wetdem::cli
