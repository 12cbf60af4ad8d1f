#include "server/handlers/samples_stream.h"

#include <cmath>
#include <sstream>

#include "rollout/api/codec.h"
#include "server/handlers/samples_export.h"
#include "server/handlers/samples_format.h"

namespace rollout::server::handlers {

using api::Json;

const double* SampleCursor::NextRow(std::int64_t* index) {
  while (!done_) {
    if (row_ < page_.indices.size()) {
      const std::size_t r = row_++;
      *index = page_.indices[r];
      return page_.values.data() + r * static_cast<std::size_t>(page_.width);
    }
    auto more = pager_.Next(page_);
    row_ = 0;
    if (!more.ok()) {
      error_ = more.error().message;
      done_ = true;
    } else if (!*more) {
      done_ = true;
    }
  }
  return nullptr;
}

namespace {

// {"run":..,"channels":[..],"first_index":k,"every":n,"indices":[..],"rows":[[..],..]}: the
// indices come before the rows, and the plan knows them without reading (sample_pager.h).
class JsonSamplesSource final : public net::ChunkSource {
 public:
  explicit JsonSamplesSource(SamplePager pager) : cursor_(std::move(pager)) {}
  std::string content_type() const override { return "application/json"; }
  std::string error() const override { return cursor_.error(); }

  bool Next(std::string& out) override {
    out.clear();
    const SamplesPlan& plan = cursor_.plan();
    switch (stage_) {
      case Stage::kHead: {
        Json channels = Json::array();
        for (const auto& c : plan.channels) channels.push_back(api::ToJson(c));
        out += R"({"run":)";
        out += Json(plan.run.id).dump();
        out += R"(,"channels":)";
        out += channels.dump(-1, ' ', false, Json::error_handler_t::replace);
        out += R"(,"first_index":)";
        out += plan.rows == 0 ? "null" : std::to_string(plan.first_index);
        out += R"(,"every":)";
        out += std::to_string(plan.every);
        out += R"(,"indices":[)";
        stage_ = Stage::kIndices;
        return true;
      }
      case Stage::kIndices:
        while (k_ < plan.rows && out.size() < net::kChunkBytes) {
          if (k_) out += ',';
          out += std::to_string(plan.IndexAt(k_));
          ++k_;
        }
        if (k_ >= plan.rows) {
          out += R"(],"rows":[)";
          stage_ = Stage::kRows;
        }
        return true;
      case Stage::kRows: {
        const auto w = static_cast<std::size_t>(plan.width());
        while (out.size() < net::kChunkBytes) {
          std::int64_t index = 0;
          const double* row = cursor_.NextRow(&index);
          if (row == nullptr) {
            if (!cursor_.error().empty()) return false;
            out += "]}";
            stage_ = Stage::kDone;
            return true;
          }
          out += rows_written_++ ? ",[" : "[";
          for (std::size_t c = 0; c < w; ++c) {
            if (c) out += ',';
            out += std::isfinite(row[c]) ? api::FormatDouble(row[c]) : "null";
          }
          out += ']';
        }
        return true;
      }
      case Stage::kDone:
        return false;
    }
    return false;
  }

 private:
  enum class Stage { kHead, kIndices, kRows, kDone };
  SampleCursor cursor_;
  Stage stage_ = Stage::kHead;
  std::int64_t k_ = 0;
  std::int64_t rows_written_ = 0;
};

// The metadata preamble, the header row, then one row per sample (samples_format.h).
class CsvSamplesSource final : public net::ChunkSource {
 public:
  explicit CsvSamplesSource(SamplePager pager) : cursor_(std::move(pager)) {}
  std::string content_type() const override { return "text/csv; charset=utf-8"; }
  std::string error() const override { return cursor_.error(); }

  bool Next(std::string& out) override {
    if (done_) return false;
    std::ostringstream text;
    const SamplesPlan& plan = cursor_.plan();
    if (!head_written_) {
      SampleTable head;
      head.run = plan.run;
      head.channels = plan.channels;
      head.rows.width = plan.width();
      text << SamplesToCsv(head);  // the preamble and the header row of an empty table
      head_written_ = true;
    }
    const auto w = static_cast<std::size_t>(plan.width());
    while (static_cast<std::size_t>(text.tellp()) < net::kChunkBytes) {
      std::int64_t index = 0;
      const double* row = cursor_.NextRow(&index);
      if (row == nullptr) {
        if (!cursor_.error().empty()) return false;
        done_ = true;
        break;
      }
      api::WriteCsvRow(text, row, w);
    }
    out = std::move(text).str();
    return true;
  }

 private:
  SampleCursor cursor_;
  bool head_written_ = false;
  bool done_ = false;
};

// A binary export (MCAP, Arrow IPC stream) through its incremental writer: rows go in one at a
// time as the pager reads them, and the writer's complete bytes go out about a piece at a time.
// Memory per response: a page of values, the writer's open chunk (MCAP: up to its chunk_bytes)
// or batch (Arrow: batch_rows rows), and one piece.
template <class Writer>
class EncodedSamplesSource final : public net::ChunkSource {
 public:
  EncodedSamplesSource(Writer writer, std::string media_type, SamplePager pager)
      : writer_(std::move(writer)), media_type_(std::move(media_type)), cursor_(std::move(pager)) {}
  std::string content_type() const override { return media_type_; }
  std::string error() const override { return cursor_.error(); }

  bool Next(std::string& out) override {
    out.clear();
    if (done_) return false;
    if (!begun_) {
      writer_.Begin(out);
      begun_ = true;
    }
    while (out.size() < net::kChunkBytes) {
      std::int64_t index = 0;
      const double* row = cursor_.NextRow(&index);
      if (row == nullptr) {
        if (!cursor_.error().empty()) return false;
        writer_.Finish(out);
        done_ = true;
        return true;
      }
      writer_.AddRows(row, 1, out);
    }
    return true;
  }

 private:
  Writer writer_;
  std::string media_type_;
  SampleCursor cursor_;
  bool begun_ = false;
  bool done_ = false;
};

}  // namespace

std::shared_ptr<net::ChunkSource> MakeSamplesSource(const std::string& format, SamplePager pager) {
  if (format == "json") return std::make_shared<JsonSamplesSource>(std::move(pager));
  if (format == "csv") return std::make_shared<CsvSamplesSource>(std::move(pager));
  const SamplesPlan& plan = pager.plan();
  if (format == "mcap") {
    api::McapWriter writer(plan.channels, McapExportOptions(plan.run));
    return std::make_shared<EncodedSamplesSource<api::McapWriter>>(std::move(writer),
                                                                   kMcapMediaType, std::move(pager));
  }
  if (format == "arrow") {
    api::ArrowStreamWriter writer(plan.channels, ArrowExportOptions(plan.run));
    return std::make_shared<EncodedSamplesSource<api::ArrowStreamWriter>>(
        std::move(writer), kArrowMediaType, std::move(pager));
  }
  return nullptr;
}

}  // namespace rollout::server::handlers
