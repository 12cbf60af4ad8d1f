#pragma once
// The bodies of GET /api/runs/{id}/samples as streamed responses (net/chunk_body.h): each
// format is a ChunkSource that formats the pages of a SamplePager (jobs/sample_pager.h) as they
// are read, about net::kChunkBytes per piece. Memory per response: one page of values
// (OpenSamples' page_values) plus one piece, and for MCAP and Arrow the encoder's open chunk or
// record batch. The bytes are those of SamplesToJson / SamplesToCsv (samples_format.h) and
// SamplesToMcap / SamplesToArrow (samples_export.h) for the same selection; a test compares them.
//
// A new format is one more ChunkSource over a SampleCursor, registered in MakeSamplesSource.
#include <memory>
#include <string>

#include "server/jobs/sample_pager.h"
#include "server/net/chunk_body.h"

namespace rollout::server::handlers {

// Walks the rows of a pager one at a time, reading the next page when one is used up.
class SampleCursor {
 public:
  explicit SampleCursor(SamplePager pager) : pager_(std::move(pager)) {}
  const SamplesPlan& plan() const { return pager_.plan(); }
  // The next row's values (plan().width() of them) and its index, or null at the end or on a
  // failure (then error() says why).
  const double* NextRow(std::int64_t* index);
  const std::string& error() const { return error_; }

 private:
  SamplePager pager_;
  SampleRows page_;
  std::size_t row_ = 0;
  bool done_ = false;
  std::string error_;
};

// "json", "csv", "mcap" or "arrow"; null for any other name.
std::shared_ptr<net::ChunkSource> MakeSamplesSource(const std::string& format, SamplePager pager);

}  // namespace rollout::server::handlers
