// georient: point-to-point ICP (see icp.hpp for the model and the stopping rules).
#include "georient/icp.hpp"

#include <nanoflann.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

#include "georient/error.hpp"

namespace georient {

namespace {

// nanoflann dataset adaptor over the columns of a 3xM matrix (no copy).
struct CloudAdaptor {
  const Eigen::Matrix3Xd* points = nullptr;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(points->cols()); }
  double kdtree_get_pt(std::uint32_t idx, std::size_t dim) const {
    return (*points)(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(idx));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;  // let nanoflann compute the bounding box
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                        CloudAdaptor, 3, std::uint32_t>;

bool finite_transform(const AffineTransform& t) {
  return t.linear.allFinite() && t.translation.allFinite();
}

void validate(const IcpOptions& options) {
  if (options.max_iterations < 1) throw Error("icp: max_iterations must be >= 1");
  // The negated comparisons also reject NaN.
  if (!(options.relative_rms_tolerance >= 0.0) || !(options.linear_tolerance >= 0.0) ||
      !(options.translation_tolerance >= 0.0)) {
    throw Error("icp: tolerances must be >= 0");
  }
  if (options.max_correspondence_distance && !(*options.max_correspondence_distance > 0.0)) {
    throw Error("icp: max_correspondence_distance must be > 0");
  }
  if (method_group(options.method) == Group::kGL3 && options.solve.scale != ScaleMode::kFixed) {
    throw Error(std::string("icp: method ") + method_name(options.method) +
                " is affine; a scale mode other than fixed is meaningless");
  }
}

}  // namespace

namespace {

constexpr NameEntry<IcpStatus> kIcpStatusNames[] = {
    {IcpStatus::kConverged, "converged"},
    {IcpStatus::kMaxIterations, "max_iterations"},
    {IcpStatus::kSolveFailed, "solve_failed"},
    {IcpStatus::kTooFewCorrespondences, "too_few_correspondences"},
    {IcpStatus::kEmptyTarget, "empty_target"},
    {IcpStatus::kNonFiniteInput, "non_finite_input"},
};

}  // namespace

EnumNames<IcpStatus> icp_status_names() { return names(kIcpStatusNames); }
const char* icp_status_name(IcpStatus status) { return icp_status_names().name(status); }
std::optional<IcpStatus> icp_status_from_name(std::string_view name) {
  return icp_status_names().from_name(name);
}

struct IcpTarget::Impl {
  Eigen::Matrix3Xd points;
  CloudAdaptor adaptor;
  std::unique_ptr<KdTree> tree;
  bool finite = true;
};

IcpTarget::IcpTarget(const Eigen::Ref<const Eigen::Matrix3Xd>& target)
    : impl_(std::make_unique<Impl>()) {
  if (target.cols() > static_cast<Eigen::Index>(std::numeric_limits<std::uint32_t>::max())) {
    throw Error("icp: target cloud larger than 2^32 points");
  }
  impl_->points = target;
  impl_->adaptor.points = &impl_->points;  // Impl lives on the heap: the address is stable
  impl_->finite = impl_->points.allFinite();
  // A NaN coordinate would corrupt the tree's splits: build only on finite data.
  if (impl_->finite && impl_->points.cols() > 0) {
    impl_->tree =
        std::make_unique<KdTree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  }
}

IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;

Eigen::Index IcpTarget::size() const { return impl_->points.cols(); }

IcpResult IcpTarget::align(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                           const IcpOptions& options) const {
  validate(options);
  IcpResult result;
  if (options.initial_transform) result.transform = *options.initial_transform;
  if (!impl_->finite || !source.allFinite() || !finite_transform(result.transform)) {
    result.status = IcpStatus::kNonFiniteInput;
    result.reason = "a source or target coordinate or the initial transform is NaN or infinite";
    return result;
  }
  if (impl_->points.cols() == 0) {
    result.status = IcpStatus::kEmptyTarget;
    result.reason = "the target cloud has no points";
    return result;
  }

  const Eigen::Index n = source.cols();
  const bool limit = options.max_correspondence_distance.has_value();
  const double max_d2 =
      limit ? *options.max_correspondence_distance * *options.max_correspondence_distance
            : std::numeric_limits<double>::infinity();
  const int needed = minimum_points(options.method);
  const bool orthogonal = method_group(options.method) != Group::kGL3;
  // The increment test watches the source centroid, so a rotation about a far-away origin (survey
  // coordinates) is not mistaken for a large translation change.
  const Eigen::Vector3d centroid =
      n > 0 ? Eigen::Vector3d(source.rowwise().mean()) : Eigen::Vector3d::Zero();

  Eigen::Matrix3Xd matched(3, n);
  Eigen::VectorXd weights;
  if (limit) weights.resize(n);

  // Finds every source point's nearest target point under `transform`; returns (pairs, rms).
  auto match = [&](const AffineTransform& transform) {
    Eigen::Index pairs = 0;
    double sum_d2 = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d y = transform * Eigen::Vector3d(source.col(i));
      std::uint32_t index = 0;
      double d2 = 0.0;
      impl_->tree->knnSearch(y.data(), 1, &index, &d2);
      matched.col(i) = impl_->points.col(static_cast<Eigen::Index>(index));
      const bool keep = d2 <= max_d2;
      if (limit) weights(i) = keep ? 1.0 : 0.0;
      if (keep) {
        ++pairs;
        sum_d2 += d2;
      }
    }
    return std::make_pair(pairs, pairs > 0 ? std::sqrt(sum_d2 / static_cast<double>(pairs)) : 0.0);
  };

  auto [pairs, rms] = match(result.transform);
  result.initial_rms = rms;
  result.rms = rms;
  result.num_correspondences = pairs;
  result.status = IcpStatus::kMaxIterations;

  // Each iteration needs the status and the transform, not the diagnostics: status-only solves.
  SolveOptions quick = options.solve;
  quick.diagnostics = false;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (pairs < needed) {
      std::ostringstream why;
      why << "iteration " << iteration + 1 << ": " << pairs << " correspondences"
          << (limit ? " within the distance limit" : "") << ", " << method_name(options.method)
          << " needs " << needed;
      result.status = IcpStatus::kTooFewCorrespondences;
      result.reason = why.str();
      return result;
    }
    const Estimate estimate = limit ? solve(options.method, source, matched, weights, quick)
                                    : solve(options.method, source, matched, quick);
    result.solve_status = estimate.status;
    if (!estimate.ok()) {
      std::ostringstream why;
      why << "iteration " << iteration + 1 << ": " << method_name(options.method)
          << " refused the correspondences (" << status_name(estimate.status)
          << "): " << estimate.reason;
      result.status = IcpStatus::kSolveFailed;
      result.reason = why.str();
      return result;
    }
    const AffineTransform previous = result.transform;
    result.transform = estimate.affine;
    if (orthogonal) result.similarity = estimate.similarity;
    result.iterations = iteration + 1;

    const Eigen::Matrix3d d_linear = result.transform.linear - previous.linear;
    const double linear_step = d_linear.norm();
    const double centroid_step =
        (d_linear * centroid + (result.transform.translation - previous.translation)).norm();

    const double previous_rms = rms;
    std::tie(pairs, rms) = match(result.transform);
    result.rms = rms;
    result.num_correspondences = pairs;

    if (linear_step <= options.linear_tolerance && centroid_step <= options.translation_tolerance) {
      result.criterion = IcpStopCriterion::kIncrement;
    } else if (rms == 0.0 ||
               std::abs(previous_rms - rms) <= options.relative_rms_tolerance * previous_rms) {
      result.criterion = IcpStopCriterion::kRmsChange;
    }
    if (result.criterion != IcpStopCriterion::kNone) {
      result.status = IcpStatus::kConverged;
      std::ostringstream why;
      why << "converged after " << result.iterations << " iterations ("
          << (result.criterion == IcpStopCriterion::kIncrement ? "increment" : "RMS change")
          << " below tolerance), RMS " << rms << " over " << pairs << " pairs";
      result.summary = why.str();
      return result;
    }
  }
  std::ostringstream why;
  why << "no convergence within " << options.max_iterations << " iterations, RMS " << rms
      << " over " << pairs << " pairs";
  result.reason = why.str();
  return result;
}

IcpResult icp(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
              const Eigen::Ref<const Eigen::Matrix3Xd>& target, const IcpOptions& options) {
  return IcpTarget(target).align(source, options);
}

}  // namespace georient
