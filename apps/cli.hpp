// georient command line: what the subcommands share. Each subcommand lives in its own file and
// registers itself with add_*_command(), which adds its options and returns the function that
// runs it after parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "georient/geodesy.hpp"

namespace georient::cli {

/// Documented exit codes (README, georient --help).
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;
constexpr int kExitUndetermined = 3;

/// A bad option value found after parsing: exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs a parsed subcommand; returns its exit code. Throws UsageError or georient::Error.
using Runner = std::function<int()>;

Runner add_solve_command(CLI::App& app);
Runner add_apply_command(CLI::App& app);
Runner add_batch_command(CLI::App& app);
Runner add_icp_command(CLI::App& app);

/// "arun_svd, arun_svd_o3, ..." for help texts and messages.
std::string method_list();
/// parse_frame, with its error turned into a UsageError naming the option.
Frame frame_option(const std::string& spec, const char* option);
/// The program's arguments, kept by main() for the reports; quoted_command_line() joins them
/// with POSIX shell quoting (an argument with anything but [A-Za-z0-9_./,:=+@%-] goes in '...').
void remember_command_line(int argc, const char* const* argv);
std::string quoted_command_line();
/// Ids from repeated and comma-separated arguments, empty ones dropped.
std::vector<std::string> split_ids(const std::vector<std::string>& args);

}  // namespace georient::cli
