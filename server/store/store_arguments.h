#pragma once
// The argument checks of run_store.h that every implementation makes before it touches its
// database, in one place so that each store refuses the same arguments with the same words
// (ServiceError::InvalidArgument naming the member; the contract suite checks it).
#include <optional>

#include "server/store/run_store.h"

namespace rollout::server {

// limit in 1..500; summary_key matching [A-Za-z0-9_]{1,64} (it is spliced into a JSON path).
std::optional<ServiceError> RefusedFilter(const RunFilter& filter);
// every >= 1.
std::optional<ServiceError> RefusedRange(const SampleRange& range);
// The refusal of a selection larger than range.max_values values.
ServiceError SelectionTooLarge(const SampleRange& range);
ServiceError UnknownRunId(const std::string& id);
// A batch whose values are not rows of its width (kInternal: the writer's mistake, not a caller's
// argument); and for Finish, a last batch of another run than the final record's.
std::optional<ServiceError> MalformedBatch(const SampleBatch& batch);
std::optional<ServiceError> MismatchedFinish(const SampleBatch& last, const RunRecord& final_record);

}  // namespace rollout::server
