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

}  // namespace georient::cli
