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
      const auto first = id.find_first_not_of(" \t"), last = id.find_last_not_of(" \t");
      if (first != std::string::npos) ids.push_back(id.substr(first, last - first + 1));
    }
  }
  return ids;
}

void add_read_options(CLI::App& app, ReadArgs& args, const std::string& columns_option,
                      bool with_sigma_unit) {
  if (!columns_option.empty()) {
    app.add_option(columns_option, args.columns,
                   "Columns of a file without a header: PNEZD-style letters (P id, N, E, Z, D "
                   "description) or names, e.g. id,n,e,h,skip");
  }
  app.add_option("--ignore-columns", args.ignore_columns,
                 "Header columns to ignore (comma separated) instead of an unknown-name error")
      ->delimiter(',');
  app.add_flag("--decimal-comma", args.decimal_comma,
               "Numbers use ',' as decimal separator (detected in ';' files; fields separated "
               "by ';', tab or blanks)");
  if (with_sigma_unit) {
    app.add_option("--sigma-unit", args.sigma_unit,
                   "Unit of the control file's sigma columns: mm, cm, m, ft or usft (converted "
                   "to the coordinate unit)");
  }
}

ReadOptions read_options(const ReadArgs& args, const Frame& frame, const std::string& columns,
                         const char* columns_option) {
  ReadOptions o;
  o.columns = columns;
  if (!o.columns.empty()) {
    try {
      check_column_spec(o.columns, frame);
    } catch (const Error& e) {
      std::string what = e.what();
      if (what.rfind("--columns", 0) == 0) what.replace(0, 9, columns_option);
      throw UsageError(what);
    }
  }
  o.ignore_columns = args.ignore_columns;
  o.decimal_comma = args.decimal_comma;
  return o;
}

}  // namespace georient::cli
