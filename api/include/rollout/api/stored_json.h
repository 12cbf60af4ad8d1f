#pragma once
// The inverse of codec.h's ToJson, for documents that codec wrote (a store's columns): members
// that are missing or of another type take the type's defaults, and a null number (a non-finite
// value when written) reads as NaN. Not for request bodies: they are checked by ParamsFromJson /
// ParseRunRequest, which name the offending field.
#include <optional>
#include <string_view>

#include "rollout/api/codec.h"

namespace rollout::api {

core::ParamSet ParamSetFromJson(const Json& params);
core::RunLayout RunLayoutFromJson(const Json& layout);
core::Summary SummaryFromJson(const Json& summary);  // in the object's (sorted) key order
core::SimStatus SimStatusFromJson(const Json& status);
// "reached_end" -> kReachedEnd, ...: the inverse of core::ToString(EndReason).
std::optional<core::EndReason> ParseEndReason(std::string_view text);

}  // namespace rollout::api
