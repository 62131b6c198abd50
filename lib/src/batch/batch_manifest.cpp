// Batch processing: the manifest (its CSV, columns and options) and the shards (batch.hpp).
#include "georient/batch.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include "georient/atomic_file.hpp"
#include "georient/error.hpp"
#include "georient/report.hpp"
#include "georient/version.hpp"
#include "text/text.hpp"
#include "workflow/solve_pipeline.hpp"

namespace georient {
namespace {

namespace fs = std::filesystem;

std::string trim(std::string_view s) { return std::string(text::trim(s)); }

using text::lower;

struct Field {
  std::string text;
  bool quoted = false;
};

// One CSV record of one line (RFC 4180 quoting, no line ends inside quotes). `where` is the
// "MANIFEST:LINE" prefix for messages.
std::vector<Field> split_csv(std::string_view line, const std::string& where) {
  std::vector<Field> fields;
  std::size_t i = 0;
  for (;;) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    Field f;
    if (i < line.size() && line[i] == '"') {
      f.quoted = true;
      const std::optional<std::size_t> closed = text::read_quoted(line, i, f.text);
      if (!closed) {
        throw Error(where + ": column " + std::to_string(fields.size() + 1) +
                    ": unterminated quote");
      }
      i = *closed;
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',') {
        throw Error(where + ": column " + std::to_string(fields.size() + 1) +
                    ": text after the closing quote");
      }
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      f.text = trim(line.substr(i, end - i));
      i = end;
    }
    fields.push_back(std::move(f));
    if (i >= line.size()) break;
    ++i;  // the ','
  }
  return fields;
}

// Flags: yes/no and the usual spellings, case-insensitive (lower-cased before the lookup).
constexpr NameEntry<bool> kFlagNames[] = {
    {true, "yes"}, {false, "no"}, {true, "true"}, {false, "false"}, {true, "1"}, {false, "0"},
};

bool flag(const std::string& value) {
  const auto v = names(kFlagNames).from_name(lower(value));
  if (!v) throw Error("expected yes or no, got '" + value + "'");
  return *v;
}

double positive_number(const std::string& value, const char* unit) {
  double v = 0.0;
  const text::NumberError e = text::parse_finite(value, v);
  if (e != text::NumberError::kNone) {
    throw Error("'" + value + "': " + text::number_error_name(e));
  }
  if (!(v > 0.0)) throw Error("must be positive" + std::string(unit) + ", got '" + value + "'");
  return v;
}

LengthUnit unit_value(const std::string& value) {
  const auto unit = length_unit_from_name(value);
  if (!unit) throw Error("unknown unit '" + value + "' (" + length_unit_names().list() + ")");
  return *unit;
}

// Ids or column names separated by ';' (or ',' inside a quoted field).
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> ids;
  std::string cur;
  auto flush = [&] {
    std::string t = trim(cur);
    if (!t.empty()) ids.push_back(std::move(t));
    cur.clear();
  };
  for (char c : text) {
    if (c == ';' || c == ',') {
      flush();
    } else {
      cur += c;
    }
  }
  flush();
  return ids;
}

// Adds held parameters (the kind and fix columns, in either order); one held twice is an error.
void add_constraints(SolveRequest& q, const ParameterConstraints& c, const std::string& what) {
  for (int k = 0; k < 7; ++k) {
    if (!c.fixed[k]) continue;
    if (q.fixed.fixed[k]) {
      throw Error(what + ": " + helmert_parameter_name(HelmertParameter(k)) +
                  " is held by both the kind and the fix column");
    }
    q.fixed.fix(HelmertParameter(k), c.value[k]);
  }
}

// One optional column: its header name and how its (non-empty) value sets the job. A new solve
// option gets one row here (and one in docs/BATCH.md; the CLI test batch_cluster.columns checks
// that every `georient solve` option has a column or a documented reason not to).
struct ColumnDef {
  const char* name;
  void (*apply)(const std::string& value, BatchJob& job);  // throws the cause (no location)
};

const ColumnDef kColumns[] = {
    {"model_frame",
     [](const std::string& v, BatchJob& j) { j.request.model_frame = parse_frame(v); }},
    {"control_frame",
     [](const std::string& v, BatchJob& j) { j.request.control_frame = parse_frame(v); }},
    {"fit_frame",
     [](const std::string& v, BatchJob& j) {
       const auto f = fit_frame_choice_from_name(v);
       if (!f) throw Error("unknown fit frame '" + v + "' (auto, enu, ecef, control)");
       j.request.fit_frame = *f;
     }},
    {"kind",
     [](const std::string& v, BatchJob& j) {
       const auto type = transform_type_from_name(v);
       const auto model = constrained_model_from_name(v);
       if (!type && (!model || *model == ConstrainedModel::kNone)) {
         throw Error("unknown kind '" + v + "' (" + transform_type_names().list() +
                     ", site4, site5, translation)");
       }
       j.request.transform_type = type ? *type : constrained_model_type(*model);
       if (!type) add_constraints(j.request, constrained_model_constraints(*model), "kind " + v);
     }},
    {"fix",  // "rx;ry;scale=1.00001" (or ',' inside a quoted field)
     [](const std::string& v, BatchJob& j) {
       std::string text = v;
       std::replace(text.begin(), text.end(), ';', ',');
       add_constraints(j.request, parse_parameter_constraints(text), "fix");
     }},
    {"method",
     [](const std::string& v, BatchJob& j) {
       j.request.method = method_from_name(v);
       if (!j.request.method) {
         throw Error("unknown method '" + v + "' (" + method_names().list() + ")");
       }
     }},
    {"scale",
     [](const std::string& v, BatchJob& j) {
       // A similarity's scale estimator: "fixed" is not one (that is kind rigid).
       const auto scale = scale_mode_from_name(v);
       if (!scale || *scale == ScaleMode::kFixed) {
         throw Error("unknown scale '" + v + "' (umeyama, horn_symmetric or horn)");
       }
       j.request.scale_mode = *scale;
     }},
    {"weights",
     [](const std::string& v, BatchJob& j) {
       const auto weighting = weighting_from_name(v);
       if (!weighting) {
         throw Error("unknown weights '" + v + "' (" + weighting_names().list() + ")");
       }
       j.request.weighting = *weighting;
     }},
    {"check", [](const std::string& v, BatchJob& j) { j.request.check_ids = split_list(v); }},
    {"refine", [](const std::string& v, BatchJob& j) { j.request.adjustment.refine = flag(v); }},
    {"snoop", [](const std::string& v, BatchJob& j) { j.request.adjustment.snoop = flag(v); }},
    {"loo",
     [](const std::string& v, BatchJob& j) { j.request.adjustment.leave_one_out = flag(v); }},
    {"robust",
     [](const std::string& v, BatchJob& j) {
       j.request.adjustment.ransac_threshold_m = positive_number(v,
                                                                 " (the RANSAC inlier "
                                                                 "threshold, metres)");
     }},
    {"loss",
     [](const std::string& v, BatchJob& j) {
       const auto colon = v.find(':');
       const auto type = loss_type_from_name(v.substr(0, colon));
       RobustLoss& loss = j.request.adjustment.loss;
       if (type == LossType::kSquared && colon == std::string::npos) {
         loss = RobustLoss();
         return;
       }
       if (!type || *type == LossType::kSquared || colon == std::string::npos) {
         throw Error("unknown loss '" + v + "' (squared, huber:M, cauchy:M: a scale in metres)");
       }
       loss.type = *type;
       loss.scale_m = positive_number(v.substr(colon + 1), " (the loss scale, metres)");
     }},
    {"alpha",
     [](const std::string& v, BatchJob& j) {
       const double a = positive_number(v, "");
       if (!(a < 0.5)) throw Error("must be in (0, 0.5), got '" + v + "'");
       j.request.adjustment.blunder_alpha = a;
     }},
    {"power",
     [](const std::string& v, BatchJob& j) {
       const double p = positive_number(v, "");
       if (!(p < 1.0)) throw Error("must be in (0, 1), got '" + v + "'");
       j.request.adjustment.power = p;
     }},
    {"sigma",
     [](const std::string& v, BatchJob& j) {
       j.request.adjustment.apriori_sigma_m = positive_number(v, " (metres)");
     }},
    {"units", [](const std::string& v, BatchJob& j) { j.request.local_unit = unit_value(v); }},
    {"check_survey_rmse",  // "H;V" (or "H,V" inside a quoted field), metres
     [](const std::string& v, BatchJob& j) {
       std::string text = v;
       std::replace(text.begin(), text.end(), ';', ',');
       j.request.check_survey_rmse = parse_check_survey_rmse(text);
     }},
    {"model_columns", [](const std::string& v, BatchJob& j) { j.request.model_read.columns = v; }},
    {"control_columns",
     [](const std::string& v, BatchJob& j) { j.request.control_read.columns = v; }},
    {"ignore_columns",
     [](const std::string& v, BatchJob& j) {
       j.request.model_read.ignore_columns = split_list(v);
       j.request.control_read.ignore_columns = j.request.model_read.ignore_columns;
     }},
    {"decimal_comma",
     [](const std::string& v, BatchJob& j) {
       j.request.model_read.decimal_comma = j.request.control_read.decimal_comma = flag(v);
     }},
    {"sigma_unit",
     [](const std::string& v, BatchJob& j) { j.request.control_read.sigma_unit = unit_value(v); }},
    {"output", nullptr},  // the caller's
};

// A header name: a required column (id, model, control) or a row of kColumns.
struct HeaderColumn {
  std::string name;                // lower case
  const ColumnDef* def = nullptr;  // nullptr for id, model, control
};

std::optional<HeaderColumn> column_named(const std::string& lower_name) {
  for (const char* required : {"id", "model", "control"}) {
    if (lower_name == required) return HeaderColumn{lower_name, nullptr};
  }
  for (const ColumnDef& c : kColumns) {
    if (lower_name == c.name) return HeaderColumn{lower_name, &c};
  }
  return std::nullopt;
}

std::string known_columns() {
  std::string s = "id, model, control";
  for (const ColumnDef& c : kColumns) s += std::string(", ") + c.name;
  return s;
}

bool valid_id(const std::string& id) {
  if (id.empty() || id[0] == '.') return false;
  return std::all_of(id.begin(), id.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '_' || c == '-';
  });
}

std::string resolve(const std::string& base_dir, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute() || base_dir.empty() || base_dir == ".") return path;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

}  // namespace

std::string BatchJob::text_report_path() const {
  return (fs::path(output_dir) / (id + ".report.txt")).string();
}

std::string BatchJob::json_report_path() const {
  return (fs::path(output_dir) / (id + ".report.json")).string();
}

std::string BatchJob::transform_path() const {
  return (fs::path(output_dir) / (id + ".transform.json")).string();
}

std::string manifest_hash(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return fmt::format("fnv1a64:{:016x}", h);
}

std::vector<std::string> manifest_column_names() {
  std::vector<std::string> out;
  for (const ColumnDef& c : kColumns) out.emplace_back(c.name);
  return out;
}

Manifest parse_manifest(std::istream& stream, const std::string& display_name,
                        const std::string& base_dir) {
  // Read whole (a manifest is small) for the hash that the summaries record.
  std::ostringstream all;
  all << stream.rdbuf();
  if (stream.bad()) throw Error(display_name + ": read error");
  const std::string bytes = all.str();
  std::istringstream in(bytes);
  Manifest m;
  m.path = display_name;
  m.hash = manifest_hash(bytes);
  std::vector<HeaderColumn> header;  // column index -> meaning
  int header_line = 0;
  std::map<std::string, std::size_t> column_index;              // lower-case name -> column index
  std::map<std::string, std::pair<std::string, int>> id_lines;  // lower-case id -> (id, line)
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string where = display_name + ":" + std::to_string(line_no);
    text::strip_cr(raw);
    if (line_no == 1) text::strip_bom(raw);
    if (raw.find('\0') != std::string::npos) throw Error(where + ": NUL byte");
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<Field> fields = split_csv(raw, where);
    if (header_line == 0) {
      header_line = line_no;
      for (std::size_t k = 0; k < fields.size(); ++k) {
        const std::string name = lower(fields[k].text);
        const std::optional<HeaderColumn> col = column_named(name);
        if (!col) {
          throw Error(where + ": column " + std::to_string(k + 1) + " (\"" + fields[k].text +
                      "\"): unknown column (known: " + known_columns() + ")");
        }
        if (column_index.count(name)) {
          throw Error(where + ": column " + std::to_string(k + 1) + " (\"" + fields[k].text +
                      "\"): duplicate column");
        }
        column_index[name] = k;
        header.push_back(*col);
      }
      for (const char* required : {"id", "model", "control"}) {
        if (!column_index.count(required)) {
          throw Error(where + ": the header has no '" + required + "' column (a manifest needs " +
                      "id, model and control)");
        }
      }
      continue;
    }
    if (fields.size() != header.size()) {
      throw Error(where + ": " + std::to_string(fields.size()) +
                  " fields, but the header on line " + std::to_string(header_line) + " has " +
                  std::to_string(header.size()));
    }
    BatchJob job;
    job.index = m.jobs.size();
    job.line = line_no;
    auto field = [&](const char* c) -> const std::string& {
      return fields[column_index.at(c)].text;
    };
    auto column_where = [&](std::size_t k) {
      return where + ": column " + std::to_string(k + 1) + " (\"" + fields[k].text +
             "\"): " + header[k].name;
    };
    job.id = field("id");
    if (!valid_id(job.id)) {
      throw Error(column_where(column_index.at("id")) +
                  ": a job id must be letters, digits, '.', '_', '-', not starting with '.'");
    }
    // Keyed by the lower-case id: ids that differ only in case name the same output files on a
    // case-insensitive file system (Windows, macOS, many shares), where one job's reports would
    // silently replace the other's.
    std::string key = job.id;
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (const auto it = id_lines.find(key); it != id_lines.end()) {
      if (it->second.first == job.id) {
        throw Error(where + ": duplicate job id \"" + job.id + "\" (first on line " +
                    std::to_string(it->second.second) + ")");
      }
      throw Error(where + ": job id \"" + job.id + "\" differs from \"" + it->second.first +
                  "\" (line " + std::to_string(it->second.second) +
                  ") only in case: their output files would be the same file on a "
                  "case-insensitive file system");
    }
    id_lines.emplace(key, std::make_pair(job.id, line_no));
    for (const char* c : {"model", "control"}) {
      if (field(c).empty()) {
        throw Error(where + ": column " + std::to_string(column_index.at(c) + 1) + ": empty " + c +
                    " path");
      }
    }
    job.request.model_path = resolve(base_dir, field("model"));
    job.request.control_path = resolve(base_dir, field("control"));
    std::string output = "out/" + job.id;
    if (column_index.count("output") && !field("output").empty()) output = field("output");
    job.output_dir = resolve(base_dir, output);
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (fields[k].text.empty() || !header[k].def || !header[k].def->apply) continue;
      try {
        header[k].def->apply(fields[k].text, job);
      } catch (const Error& e) {
        throw Error(column_where(k) + ": " + e.what());
      }
    }
    // What the row's options say together, as `georient solve` checks them (any column order).
    AdjustmentRequest& adj = job.request.adjustment;
    if (adj.loss.type != LossType::kSquared) {
      if (adj.snoop) {
        throw Error(where + ": snoop tests a least-squares adjustment: no loss with it");
      }
      adj.refine = true;  // a robust loss is a refinement's, as with `solve --loss`
    }
    try {
      solve_stages::validate_request(job.request);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    m.jobs.push_back(std::move(job));
  }
  if (header_line == 0) throw Error(display_name + ":" + std::to_string(line_no) + ": no header");
  if (m.jobs.empty()) {
    throw Error(display_name + ":" + std::to_string(line_no) +
                ": no jobs after the header on line " + std::to_string(header_line));
  }
  return m;
}

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the manifest");
  return parse_manifest(in, path, fs::path(path).parent_path().string());
}

Shard parse_shard(std::string_view text, int index_base) {
  const std::string quoted = "shard '" + std::string(text) + "': ";
  if (index_base != 0 && index_base != 1) {
    throw Error(quoted + "the index base is 0 or 1, not " + std::to_string(index_base));
  }
  if (text.empty()) {
    throw Error(quoted + "empty (an unset variable?); expected K/N, e.g. 3/8");
  }
  const auto slash = text.find('/');
  // Plain decimal digits, no sign, blank or leading zero: "01/4" is refused, not read as 1/4.
  auto number = [](std::string_view s, int& out) {
    if (s.empty() || s.size() > 9 || (s.size() > 1 && s.front() == '0')) return false;
    if (!std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
      return false;
    }
    return text::parse_number(s, out) == text::NumberError::kNone;
  };
  int k = 0, n = 0;
  if (slash == std::string_view::npos || !number(text.substr(0, slash), k) ||
      !number(text.substr(slash + 1), n)) {
    throw Error(quoted +
                "expected K/N, two numbers without sign, blanks or leading zeros, e.g. 3/8");
  }
  if (n < 1) throw Error(quoted + "N must be at least 1");
  if (index_base == 1 && k == 0) {
    throw Error(quoted + "shards are numbered from 1 to N; for a 0-based array task id give " +
                "--shard-index-base 0 (or --shard $((ID+1))/N)");
  }
  if (k < index_base || k > n - 1 + index_base) {
    throw Error(quoted + (index_base == 1 ? "need 1 <= K <= N" : "need 0 <= K <= N-1 (0-based)"));
  }
  return Shard{k + 1 - index_base, n};
}

std::string shard_summary_stem(const std::string& stem, const Shard& shard) {
  if (shard.count == 1) return stem;
  return stem + "-shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
}

bool in_shard(std::size_t job_index, const Shard& shard) {
  return job_index % static_cast<std::size_t>(shard.count) ==
         static_cast<std::size_t>(shard.index - 1);
}

}  // namespace georient
