#pragma once
// A run's samples as an MCAP file (the `foxglove/mcap` specification, docs/specification, major
// version 0), written incrementally so it can be streamed: Begin, then AddRows batch by batch,
// then Finish. Layout of what it writes:
//
//   magic  Header  Metadata("rollout")  Schema(1)  Channel(1)
//   { Chunk(records: Message ...)  MessageIndex(channel 1) } ...     (data section)
//   DataEnd(CRC32 of every byte from the leading magic to here)
//   Schema  Channel  Statistics  MetadataIndex  ChunkIndex ...        (summary, grouped by opcode)
//   SummaryOffset per group  Footer(summary CRC)  magic
//
// One channel: one Message per row; its data is a JSON object {"t":..,"x":..,...} of the row's
// values (shortest round-trip text, so a reader's double equals the stored one bit for bit; a
// non-finite value is null, as JSON has no NaN). log_time = publish_time = round(t * 1e9) ns of
// simulated time (the specification's Timestamp is a uint64 of ns from a user-chosen epoch: here,
// the start of the run). The schema is a JSON Schema (encoding `jsonschema`) whose properties are
// the channels, with the unit in each description; message encoding `json`.
// Chunks are not compressed (compression ""); each carries the CRC32 of its records, and each is
// followed by a MessageIndex so a reader seeks by time through the summary's ChunkIndex records.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rollout/core/channels.h"

namespace rollout::api {

struct McapOptions {
  std::string topic = "/rollout/samples";  // the channel's topic
  std::string schema_name = "rollout.Samples";
  // One Metadata record named "rollout" (e.g. run, scenario, seed, params); none if empty.
  std::vector<std::pair<std::string, std::string>> metadata;
  // A chunk is closed when its uncompressed records reach this many bytes (the last one may be
  // smaller). Smaller chunks mean finer seeking and a larger index; 1 MiB suits runs of 10^4-10^5
  // rows of a few dozen channels.
  std::size_t chunk_bytes = 1u << 20;
  std::string library = "rollout";  // the Header's library field
};

class McapWriter {
 public:
  // channels[0] is t [s]; every row has channels.size() values (precondition: at least one).
  McapWriter(std::vector<core::ChannelInfo> channels, McapOptions options);

  // Each call appends the bytes that are complete to `out` (the caller sends or writes them).
  void Begin(std::string& out);
  // `rows` rows, row-major: values[r * width + c]. A row whose t is negative or not finite gets
  // log_time 0. Bytes come out a chunk at a time.
  void AddRows(const double* values, std::size_t rows, std::string& out);
  void Finish(std::string& out);

  std::size_t width() const { return channels_.size(); }
  std::uint64_t bytes_written() const { return offset_; }
  std::uint64_t message_count() const { return message_count_; }

  // t [s] -> the log_time of its message [ns].
  static std::uint64_t LogTimeNs(double t);
  // The JSON Schema of the channels (what the Schema record holds).
  static std::string JsonSchema(const std::vector<core::ChannelInfo>& channels,
                                const std::string& title);

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time, end_time, chunk_offset, chunk_length, message_index_offset,
        message_index_length, records_size;
  };
  void Emit(const std::string& bytes, std::string& out);
  void FlushChunk(std::string& out);

  std::vector<core::ChannelInfo> channels_;
  McapOptions options_;
  std::vector<std::string> keys_;  // "\"name\":" for each channel, JSON-escaped once
  std::string schema_record_, channel_record_;

  std::uint64_t offset_ = 0;    // bytes emitted so far
  std::uint32_t data_crc_ = 0;  // zlib crc32 of the data section so far
  bool in_data_ = true;         // false once DataEnd is out
  bool begun_ = false, finished_ = false;

  std::string chunk_;  // the open chunk's records
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_index_;  // (log_time, offset in chunk_)
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndexEntry> chunks_;

  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  std::uint64_t metadata_offset_ = 0, metadata_length_ = 0;
  std::string message_;  // scratch: one message's JSON
};

}  // namespace rollout::api
