#include "server/jobs/sample_pager.h"

#include <algorithm>
#include <limits>

namespace rollout::server {

SamplePager::SamplePager(std::shared_ptr<RunStore> store, SamplesPlan plan,
                         std::int64_t page_values)
    : store_(std::move(store)),
      plan_(std::move(plan)),
      page_rows_(std::max<std::int64_t>(1, page_values / std::max(1, plan_.width()))) {}

ServiceResult<Done> SamplePager::Prime() {
  if (primed_) return Done{};
  auto more = Next(primed_page_);
  if (!more.ok()) return more.error();
  primed_ = true;
  primed_more_ = *more;
  return Done{};
}

ServiceResult<bool> SamplePager::Next(SampleRows& page) {
  if (primed_) {
    primed_ = false;
    page = std::move(primed_page_);
    return primed_more_;
  }
  page.indices.clear();
  page.values.clear();
  if (next_k_ >= plan_.rows) return false;
  const std::int64_t k_end = std::min(plan_.rows, next_k_ + page_rows_);
  SampleRange range;
  range.begin_index = plan_.IndexAt(next_k_);
  // One past the last selected index of the page (<= end_index, so no overflow).
  range.end_index = plan_.IndexAt(k_end - 1) + 1;
  range.t_from = plan_.from;
  range.t_to = plan_.to;
  range.every = plan_.every;
  range.columns = plan_.columns;
  range.max_values = std::numeric_limits<std::int64_t>::max();  // the plan checked the cap
  auto rows = store_->ReadSamples(plan_.run.id, range);
  if (!rows.ok()) return rows.error();
  // The plan promised exactly these indices; anything else means the rows changed under us
  // (the run was deleted and its id reused cannot happen, but a store fault can).
  const std::int64_t n = k_end - next_k_;
  bool same = rows->rows() == n && (n == 0 || rows->width == plan_.width());
  for (std::int64_t i = 0; same && i < n; ++i) {
    same = rows->indices[static_cast<size_t>(i)] == plan_.IndexAt(next_k_ + i);
  }
  if (!same) {
    return ServiceError::Internal("store: the samples of run " + plan_.run.id +
                                  " changed while they were read (rows " +
                                  std::to_string(range.begin_index) + ".." +
                                  std::to_string(range.end_index) + ")");
  }
  page = std::move(*rows);
  next_k_ = k_end;
  return true;
}

}  // namespace rollout::server
