#include "cli.hpp"

#include <sstream>

#include "georient/closed_form.hpp"
#include "georient/error.hpp"

namespace georient::cli {

std::string method_list() {
  std::string s;
  for (Method m : all_methods()) s += std::string(s.empty() ? "" : ", ") + method_name(m);
  return s;
}

Frame frame_option(const std::string& spec, const char* option) {
  try {
    return parse_frame(spec);
  } catch (const Error& e) {
    throw UsageError(std::string(option) + ": " + e.what());
  }
}

std::vector<std::string> split_ids(const std::vector<std::string>& args) {
  std::vector<std::string> ids;
  for (const std::string& a : args) {
    std::stringstream ss(a);
    std::string id;
    while (std::getline(ss, id, ',')) {
      if (!id.empty()) ids.push_back(id);
    }
  }
  return ids;
}

namespace {
std::vector<std::string>& command_line_args() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

void remember_command_line(int argc, const char* const* argv) {
  command_line_args().assign(argv, argv + argc);
}

std::string quoted_command_line() {
  std::string out;
  for (const std::string& a : command_line_args()) {
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                         "0123456789_./,:=+@%-") == std::string::npos;
    if (!out.empty()) out += ' ';
    if (plain) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

}  // namespace georient::cli
