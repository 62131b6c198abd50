// Stages 1 and 2 of run_solve (solve_pipeline.hpp): validate the request, then stream both files
// into compact columns and pair them by id.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "georient/error.hpp"
#include "solve_pipeline.hpp"

namespace georient::solve_stages {

void IdList::push_back(std::string_view id) {
  chars_.append(id);
  end_.push_back(chars_.size());
}

void IdList::keep(const std::vector<bool>& mask) {
  std::size_t out = 0, chars = 0, begin = 0;
  for (std::size_t i = 0; i < end_.size(); ++i) {
    const std::size_t end = end_[i];
    if (mask[i]) {
      if (chars != begin) {  // leftwards: the destination starts before the source
        std::copy(chars_.begin() + static_cast<std::ptrdiff_t>(begin),
                  chars_.begin() + static_cast<std::ptrdiff_t>(end),
                  chars_.begin() + static_cast<std::ptrdiff_t>(chars));
      }
      chars += end - begin;
      end_[out++] = chars;
    }
    begin = end;
  }
  chars_.resize(chars);
  end_.resize(out);
}

void validate_request(const SolveRequest& req) {
  if (req.control_frame.kind != FrameKind::kLocal && req.local_unit != LengthUnit::kUnknown &&
      req.local_unit != LengthUnit::kMetre) {
    throw Error(std::string("--units ") + length_unit_name(req.local_unit) +
                ": the control frame '" + to_string(req.control_frame) +
                "' is Earth-tied, in metres");
  }
  if (req.transform_type == TransformType::kAffine && req.method &&
      *req.method != Method::kAffine) {
    throw Error(std::string("--kind affine needs --method affine, not ") +
                method_name(*req.method));
  }
  if (req.transform_type != TransformType::kAffine && req.method &&
      *req.method == Method::kAffine) {
    throw Error(std::string("--method affine gives an affine transform: use --kind affine"));
  }
  if ((req.fit_frame == FitFrameChoice::kEnu || req.fit_frame == FitFrameChoice::kEcef) &&
      req.control_frame.kind == FrameKind::kLocal) {
    throw Error(req.control_path + ": --fit-frame " + fit_frame_choice_name(req.fit_frame) +
                " needs Earth-tied control, but the control frame is 'local'");
  }
  if (req.fixed.any()) {
    const std::string fix = "held parameters (" + req.fixed.to_text() + ")";
    if (req.transform_type == TransformType::kAffine) {
      throw Error(fix + ": an affine transform has none of rx ry rz tx ty tz scale to hold");
    }
    if (req.transform_type == TransformType::kRigid &&
        req.fixed.is_fixed(HelmertParameter::kScale)) {
      throw Error(fix +
                  ": a rigid transform holds the scale at 1 already; for another known "
                  "scale use --kind similarity --fix scale=VALUE");
    }
    if (req.adjustment.snoop || req.adjustment.ransac_threshold_m || req.adjustment.leave_one_out) {
      throw Error(fix +
                  ": not with --snoop, --robust (RANSAC) or --loo, whose refits use the "
                  "unconstrained closed form (a camera model as the model: add --no-robust)");
    }
  }
  if (req.adjustment.snoop && req.adjustment.ransac_threshold_m) {
    throw Error("--snoop and --robust are alternatives: RANSAC already rejects the outliers");
  }
  // The reader would find a bad column spec too, but only after opening the file.
  const auto check_columns = [](const std::string& path, const ReadOptions& o, const Frame& f) {
    if (o.columns.empty()) return;
    try {
      check_column_spec(o.columns, f);
    } catch (const Error& e) {
      throw Error(path + ": " + e.what());
    }
  };
  check_columns(req.model_path, req.model_read, req.model_frame);
  check_columns(req.control_path, req.control_read, req.control_frame);
}

namespace {

// 3xN columns grown by doubling; conservativeResize reallocates in place where it can (realloc),
// so growing does not hold the old and the new block at once.
void append(Eigen::Matrix3Xd& m, Eigen::Index& size, const Eigen::Vector3d& v) {
  if (size == m.cols()) m.conservativeResize(3, std::max<Eigen::Index>(4096, 2 * m.cols()));
  m.col(size++) = v;
}

// Model ids -> model index, open addressing at most half full (8 bytes a point).
class IdIndex {
 public:
  static constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();
  explicit IdIndex(const IdList& ids) : ids_(ids) {
    if (ids.size() >= kEmpty) throw Error("more than 4294967294 points in one file");
    std::size_t slots = 16;
    while (slots < 2 * ids.size()) slots *= 2;
    table_.assign(slots, kEmpty);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      table_[probe(ids[i])] = static_cast<std::uint32_t>(i);
    }
  }
  // The index of `id`, or kEmpty.
  std::uint32_t find(std::string_view id) const { return table_[probe(id)]; }

 private:
  // The slot holding `id`, or the empty slot where it would go (ids are unique in their file).
  std::size_t probe(std::string_view id) const {
    const std::size_t mask = table_.size() - 1;
    std::size_t s = std::hash<std::string_view>{}(id)&mask;
    while (table_[s] != kEmpty && ids_[table_[s]] != id) s = (s + 1) & mask;
    return s;
  }
  const IdList& ids_;
  std::vector<std::uint32_t> table_;
};

// The same check read_coordinate_file makes: an option that would change nothing is a mistake.
void check_sigma_unit(const CoordinateReader& reader, const ReadOptions& o) {
  if (o.sigma_unit && reader.format().sigma_layout == SigmaLayout::kNone) {
    throw Error(reader.name() + ": --sigma-unit " + length_unit_name(*o.sigma_unit) +
                " was given, but the file has no sigma columns");
  }
}

// Keeps the columns whose mask entry is true, in order, in place.
template <typename Vector>
void keep(Vector& v, const std::vector<bool>& mask) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i]) v[out++] = v[i];
  }
  v.resize(out);
}
void keep(Eigen::Matrix3Xd& m, const std::vector<bool>& mask) {
  Eigen::Index out = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i]) m.col(out++) = m.col(static_cast<Eigen::Index>(i));
  }
  m.conservativeResize(3, out);
}

}  // namespace

PairedPoints read_and_match(const SolveRequest& req) {
  PairedPoints p;
  const bool keep_covariances = req.adjustment.any();
  bool model_sigmas = false, control_sigmas = false;
  {  // the model file in file order, or the points the request holds (a camera model's centres)
    Eigen::Index n = 0;
    const auto take = [&](const CoordinateRecord& rec) {
      p.ids.push_back(rec.id);
      append(p.model, n, rec.coords);
      p.model_line.push_back(rec.line);
      model_sigmas = rec.covariance.has_value();
      if (rec.use != PointUse::kUnspecified) {  // one place decides what a point is for
        throw Error(req.model_path + ":" + std::to_string(rec.line) +
                    ": a point-type column (control, check, ignore) is read from the control "
                    "file only; drop it from the model file (or name it skip)");
      }
      if (rec.known !=
          KnownComponents::kAll) {  // the type column is refused above; a library caller
        throw Error(req.model_path + ":" + std::to_string(rec.line) + ": point '" + rec.id +
                    "': a model point is 3-D (only control points may be partial)");
      }
      if (keep_covariances && rec.covariance) p.model_covariance.push_back(*rec.covariance);
    };
    if (req.model_points) {
      for (const CoordinateRecord& rec : req.model_points->records) take(rec);
    } else {
      CoordinateReader reader(req.model_path, req.model_frame, req.model_read);
      CoordinateRecord rec;
      while (reader.next(rec)) take(rec);
      check_sigma_unit(reader, req.model_read);
    }
    p.model.conservativeResize(3, n);
  }
  const std::size_t n = p.ids.size();
  p.control.resize(3, static_cast<Eigen::Index>(n));
  p.control_line.assign(n, 0);  // 0: no partner (lines start at 1)
  const bool keep_traces = req.weighting == Weighting::kSigma;
  const IdIndex index(p.ids);
  std::vector<PointUse> use(n, PointUse::kUnspecified);  // the control file's type column
  {  // the control file: each record into its model partner's column
    CoordinateReader reader(req.control_path, req.control_frame, req.control_read);
    CoordinateRecord rec;
    while (reader.next(rec)) {
      control_sigmas = rec.covariance.has_value();
      if (rec.covariance) {
        const double s = std::sqrt(rec.covariance->trace() / 3.0);
        p.control_smallest_sigma = std::min(p.control_smallest_sigma.value_or(s), s);
      }
      const std::uint32_t k = index.find(rec.id);
      if (k == IdIndex::kEmpty) {
        p.only_in_control.push_back(std::move(rec.id));
        continue;
      }
      p.control.col(k) = rec.coords;
      p.control_line[k] = rec.line;
      use[k] = rec.use;
      if (rec.known != KnownComponents::kAll) {
        if (p.known.empty()) p.known.assign(n, 7);
        p.known[k] = static_cast<unsigned char>(known_mask(rec.known));
      }
      if (!rec.covariance) continue;
      if (keep_covariances) {
        if (p.control_covariance.empty()) p.control_covariance.resize(n);
        p.control_covariance[k] = *rec.covariance;
      }
      if (keep_traces) {
        if (p.control_trace.empty()) p.control_trace.resize(n);
        p.control_trace[k] = rec.covariance->trace();
      }
    }
    check_sigma_unit(reader, req.control_read);
  }
  // Check points: each must be a common id, and --check must agree with the type column.
  p.check.assign(n, false);
  for (std::size_t k = 0; k < n; ++k) p.check[k] = use[k] == PointUse::kCheck;
  for (const std::string& id : req.check_ids) {
    const std::uint32_t k = index.find(id);
    if (k != IdIndex::kEmpty && p.control_line[k] != 0) {
      if (use[k] == PointUse::kControl || use[k] == PointUse::kIgnore) {
        throw RequestError("check point '" + id + "' (--check) is typed '" +
                           point_use_name(use[k]) + "' in " + req.control_path + ":" +
                           std::to_string(p.control_line[k]) +
                           ": the two disagree; change the type column or --check");
      }
      p.check[k] = true;
      continue;
    }
    const bool in_control = std::find(p.only_in_control.begin(), p.only_in_control.end(), id) !=
                            p.only_in_control.end();
    throw RequestError("check point '" + id + "' is not in both files (" + req.model_path + ": " +
                       (k != IdIndex::kEmpty ? "present" : "missing") + ", " + req.control_path +
                       ": " + (in_control ? "present" : "missing") + ")");
  }
  // Keep the common points, in model order; list the others.
  std::vector<bool> common(n);
  for (std::size_t i = 0; i < n; ++i) {
    common[i] = p.control_line[i] != 0 && use[i] != PointUse::kIgnore;
    if (p.control_line[i] == 0) p.only_in_model.emplace_back(p.ids[i]);
    if (use[i] == PointUse::kIgnore) p.ignored.emplace_back(p.ids[i]);
  }
  if (!p.only_in_model.empty() || !p.ignored.empty()) {
    p.ids.keep(common);
    keep(p.model, common);
    keep(p.control, common);
    keep(p.model_line, common);
    keep(p.control_line, common);
    keep(p.check, common);
    if (!p.model_covariance.empty()) keep(p.model_covariance, common);
    if (!p.control_covariance.empty()) keep(p.control_covariance, common);
    if (!p.control_trace.empty()) keep(p.control_trace, common);
    if (!p.known.empty()) keep(p.known, common);
  }
  // Partial points are control points: a check point is compared in 3-D.
  for (std::size_t i = 0; i < p.known.size(); ++i) {
    if (p.known[i] != 7 && p.check[i]) {
      throw RequestError("check point '" + std::string(p.ids[i]) + "' (--check) is typed " +
                         (p.known[i] == 3 ? "horizontal" : "height") + " in " + req.control_path +
                         ":" + std::to_string(p.control_line[i]) +
                         ": partial points are control points only");
    }
  }
  if (std::find_if(p.known.begin(), p.known.end(), [](unsigned char m) { return m != 7; }) ==
      p.known.end()) {
    p.known.clear();  // the partial points were ignored or unmatched
  }
  p.model_sigmas = model_sigmas && !p.ids.empty();
  p.control_sigmas = control_sigmas && !p.ids.empty();
  return p;
}

}  // namespace georient::solve_stages
