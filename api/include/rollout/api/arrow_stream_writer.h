#pragma once
// A run's samples in the Apache Arrow IPC streaming format (media type
// application/vnd.apache.arrow.stream; the Arrow columnar format specification, "Serialization
// and Interprocess Communication (IPC)", metadata version V5), written incrementally: Begin
// writes the Schema message, AddRows buffers rows and writes a RecordBatch message each time
// `batch_rows` rows are in, Finish writes the last (partial) batch and the end-of-stream marker.
//
// Schema: one non-nullable float64 field per channel, named as the channel, with field metadata
// {"unit": ..., "description": ...}; the run's metadata (run id, scenario, params, ...) is the
// schema's custom metadata. Values are copied bit for bit (NaN payloads and -0.0 included); no
// value is null, so no validity bitmap is written (null_count 0, a zero-length buffer).
//
// Each message is: 0xFFFFFFFF, int32 metadata length, a flatbuffer `Message` padded to 8 bytes,
// then the body (the columns' value buffers, each a multiple of 8 bytes). The flatbuffers are
// written by hand (arrow_stream_writer.cc) rather than with the flatbuffers compiler: the four
// tables used (Message, Schema, Field, RecordBatch) are small and fixed.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rollout/core/channels.h"

namespace rollout::api {

struct ArrowOptions {
  std::vector<std::pair<std::string, std::string>> metadata;  // the schema's custom metadata
  // Rows per RecordBatch (the last one may have fewer). 64 Ki rows of 23 channels is 12 MiB of
  // buffered values; a reader gets few, long column chunks.
  std::size_t batch_rows = 65536;
};

class ArrowStreamWriter {
 public:
  // Every row has channels.size() values (precondition: at least one channel).
  ArrowStreamWriter(std::vector<core::ChannelInfo> channels, ArrowOptions options);

  // Each call appends the complete bytes to `out`.
  void Begin(std::string& out);
  // `rows` rows, row-major: values[r * width + c].
  void AddRows(const double* values, std::size_t rows, std::string& out);
  void Finish(std::string& out);

  std::size_t width() const { return channels_.size(); }
  std::uint64_t batches_written() const { return batches_; }

  static constexpr const char* kMediaType = "application/vnd.apache.arrow.stream";

 private:
  void FlushBatch(std::string& out);

  std::vector<core::ChannelInfo> channels_;
  ArrowOptions options_;
  std::vector<std::vector<double>> columns_;  // the open batch, one vector per channel
  std::uint64_t batches_ = 0;
  bool begun_ = false, finished_ = false;
};

}  // namespace rollout::api
