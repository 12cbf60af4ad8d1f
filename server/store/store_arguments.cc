#include "server/store/store_arguments.h"

#include <string>

namespace rollout::server {
namespace {

bool IsSummaryKey(const std::string& key) {
  if (key.empty() || key.size() > 64) return false;
  for (char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

std::optional<ServiceError> RefusedFilter(const RunFilter& filter) {
  if (filter.limit < 1 || filter.limit > 500) {
    return ServiceError::InvalidArgument("limit",
                                         "must be in 1..500, got " + std::to_string(filter.limit));
  }
  if (filter.summary_key && !IsSummaryKey(*filter.summary_key)) {
    return ServiceError::InvalidArgument("summary_key", "must match [A-Za-z0-9_]{1,64}");
  }
  return std::nullopt;
}

std::optional<ServiceError> RefusedRange(const SampleRange& range) {
  if (range.every < 1) {
    return ServiceError::InvalidArgument("every",
                                         "must be >= 1, got " + std::to_string(range.every));
  }
  return std::nullopt;
}

ServiceError SelectionTooLarge(const SampleRange& range) {
  return ServiceError::InvalidArgument(
      "max_values", "of " + std::to_string(range.max_values) +
                        " is exceeded by the selection; decimate (every) or narrow t_from/t_to");
}

ServiceError UnknownRunId(const std::string& id) {
  return ServiceError::NotFound("no run with id '" + id + "'");
}

std::optional<ServiceError> MalformedBatch(const SampleBatch& b) {
  if (b.width > 0 && static_cast<std::int64_t>(b.values.size()) == b.rows() * b.width) {
    return std::nullopt;
  }
  return ServiceError::Internal("store: malformed sample batch for run " + b.run_id);
}

std::optional<ServiceError> MismatchedFinish(const SampleBatch& last, const RunRecord& final_record) {
  if (auto malformed = MalformedBatch(last)) return malformed;
  if (last.run_id == final_record.id) return std::nullopt;
  return ServiceError::Internal("store: the last batch of run " + last.run_id +
                                " came with the final record of run " + final_record.id);
}

}  // namespace rollout::server
