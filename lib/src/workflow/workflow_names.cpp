// georient: the name tables of the solve request's enums (workflow.hpp; names.hpp).
#include <optional>
#include <string_view>

#include "georient/workflow.hpp"

namespace georient {
namespace {

constexpr NameEntry<FitFrameChoice> kFitFrameChoiceNames[] = {
    {FitFrameChoice::kAuto, "auto"},
    {FitFrameChoice::kEnu, "enu"},
    {FitFrameChoice::kEcef, "ecef"},
    {FitFrameChoice::kControl, "control"},
};

constexpr NameEntry<Weighting> kWeightingNames[] = {
    {Weighting::kUnit, "unit"},
    {Weighting::kSigma, "sigma"},
};

}  // namespace

EnumNames<FitFrameChoice> fit_frame_choice_names() { return names(kFitFrameChoiceNames); }
const char* fit_frame_choice_name(FitFrameChoice choice) {
  return fit_frame_choice_names().name(choice);
}
std::optional<FitFrameChoice> fit_frame_choice_from_name(std::string_view name) {
  return fit_frame_choice_names().from_name(name);
}

EnumNames<Weighting> weighting_names() { return names(kWeightingNames); }
const char* weighting_name(Weighting weighting) { return weighting_names().name(weighting); }
std::optional<Weighting> weighting_from_name(std::string_view name) {
  return weighting_names().from_name(name);
}

}  // namespace georient
