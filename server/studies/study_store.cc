#include "server/studies/study_store.h"

namespace rollout::server {

const char* ToString(StudyStatus status) {
  switch (status) {
    case StudyStatus::kQueued: return "queued";
    case StudyStatus::kRunning: return "running";
    case StudyStatus::kSucceeded: return "succeeded";
    case StudyStatus::kFailed: return "failed";
    case StudyStatus::kCancelled: return "cancelled";
  }
  return "failed";
}

std::optional<StudyStatus> ParseStudyStatus(std::string_view text) {
  for (StudyStatus s : {StudyStatus::kQueued, StudyStatus::kRunning, StudyStatus::kSucceeded,
                        StudyStatus::kFailed, StudyStatus::kCancelled}) {
    if (text == ToString(s)) return s;
  }
  return std::nullopt;
}

bool IsFinished(StudyStatus status) {
  return status == StudyStatus::kSucceeded || status == StudyStatus::kFailed ||
         status == StudyStatus::kCancelled;
}

std::optional<ServiceError> RefusedStudyFilter(const StudyFilter& filter) {
  if (filter.limit < 1 || filter.limit > 500) {
    return ServiceError::InvalidArgument("limit",
                                         "must be in 1..500, got " + std::to_string(filter.limit));
  }
  return std::nullopt;
}

}  // namespace rollout::server
