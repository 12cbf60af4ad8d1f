#include "rollout/api/stored_json.h"

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rollout::api {
namespace {

double NumberOr(const Json& j, double fallback) {
  if (j.is_number()) return j.get<double>();
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : fallback;
}

double MemberNumber(const Json& object, const char* key, double fallback) {
  auto it = object.find(key);
  return it == object.end() ? fallback : NumberOr(*it, fallback);
}

std::string MemberString(const Json& object, const char* key) {
  auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

core::ParamSet ParamSetFromJson(const Json& params) {
  core::ParamSet out;
  if (!params.is_object()) return out;
  for (const auto& [name, value] : params.items()) {
    if (value.is_string()) {
      out.Set(name, value.get<std::string>());
    } else if (value.is_array()) {
      std::vector<double> v;
      v.reserve(value.size());
      for (const Json& x : value) v.push_back(NumberOr(x, 0.0));
      out.Set(name, std::move(v));
    } else {
      out.Set(name, NumberOr(value, 0.0));
    }
  }
  return out;
}

core::RunLayout RunLayoutFromJson(const Json& layout) {
  core::RunLayout out;
  if (!layout.is_object()) return out;
  if (auto it = layout.find("channels"); it != layout.end() && it->is_array()) {
    for (const Json& c : *it) {
      if (!c.is_object()) continue;
      out.channels.push_back(
          {MemberString(c, "name"), MemberString(c, "unit"), MemberString(c, "description")});
    }
  }
  if (auto it = layout.find("settable_states"); it != layout.end() && it->is_array()) {
    for (const Json& n : *it) {
      if (n.is_string()) out.settable_states.push_back(n.get<std::string>());
    }
  }
  out.output_dt = MemberNumber(layout, "output_dt", 0.0);
  out.t_end = MemberNumber(layout, "t_end", 0.0);
  return out;
}

core::Summary SummaryFromJson(const Json& summary) {
  core::Summary out;
  if (!summary.is_object()) return out;
  for (const auto& [key, value] : summary.items()) out.emplace_back(key, NumberOr(value, 0.0));
  return out;
}

std::optional<core::EndReason> ParseEndReason(std::string_view text) {
  for (core::EndReason r :
       {core::EndReason::kReachedEnd, core::EndReason::kCancelled, core::EndReason::kDiverged,
        core::EndReason::kStepFailed, core::EndReason::kNumericalFailure,
        core::EndReason::kInvalid}) {
    if (text == core::ToString(r)) return r;
  }
  return std::nullopt;
}

core::SimStatus SimStatusFromJson(const Json& status) {
  core::SimStatus out;
  if (!status.is_object()) return out;
  out.reason = ParseEndReason(MemberString(status, "reason")).value_or(core::EndReason::kInvalid);
  out.t = MemberNumber(status, "t", 0.0);
  out.message = MemberString(status, "message");
  if (auto it = status.find("state_index"); it != status.end() && it->is_number_integer()) {
    out.state_index = it->get<int>();
  }
  out.state_name = MemberString(status, "state_name");
  out.cpu_time_s = MemberNumber(status, "cpu_time_s", 0.0);
  return out;
}

}  // namespace rollout::api
