#include "rollout/api/mcap_writer.h"

#include <zlib.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>

#include "le_bytes.h"
#include "rollout/api/codec.h"

namespace rollout::api {
namespace {

// Opcodes (specification, Records).
constexpr std::uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04,
                       kMessage = 0x05, kChunk = 0x06, kMessageIndex = 0x07,
                       kChunkIndex = 0x08, kStatistics = 0x0B, kMetadata = 0x0C,
                       kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F;
constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::uint16_t kSchemaId = 1, kChannelId = 1;
// A record is <opcode uint8><content length uint64><content>.
constexpr std::size_t kRecordPrefix = 1 + 8;

std::uint32_t Crc32(std::uint32_t crc, const std::string& bytes) {
  // zlib's crc32 takes a uInt length: feed large buffers in pieces.
  const auto* p = reinterpret_cast<const Bytef*>(bytes.data());
  std::size_t n = bytes.size();
  while (n > 0) {
    const auto piece = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, p, piece));
    p += piece;
    n -= piece;
  }
  return crc;
}

// String: uint32 byte length, then the UTF-8 bytes.
void PutString(std::string& out, const std::string& s) {
  le::U32(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}

// Map<string, string>: uint32 byte length of the entries, then key, value, key, value...
void PutStringMap(std::string& out, const std::vector<std::pair<std::string, std::string>>& m) {
  std::string entries;
  for (const auto& [k, v] : m) {
    PutString(entries, k);
    PutString(entries, v);
  }
  le::U32(out, static_cast<std::uint32_t>(entries.size()));
  out += entries;
}

// Map<uint16, uint64> with the one channel.
void PutChannelMap(std::string& out, std::uint64_t value) {
  le::U32(out, 2 + 8);
  le::U16(out, kChannelId);
  le::U64(out, value);
}

std::string Record(std::uint8_t opcode, const std::string& content) {
  std::string r;
  r.reserve(kRecordPrefix + content.size());
  le::U8(r, opcode);
  le::U64(r, content.size());
  r += content;
  return r;
}

}  // namespace

std::uint64_t McapWriter::LogTimeNs(double t) {
  if (!(t > 0.0)) return 0;  // negative, zero or NaN
  const double ns = std::round(t * 1e9);
  // 2^64 ns is 584 years of simulated time: beyond that (or inf), saturate.
  if (!(ns < 18446744073709551616.0)) return UINT64_MAX;
  return static_cast<std::uint64_t>(ns);
}

std::string McapWriter::JsonSchema(const std::vector<core::ChannelInfo>& channels,
                                   const std::string& title) {
  // Properties in channel order (ordered_json: a reader listing them shows t first).
  using OrderedJson = nlohmann::ordered_json;
  OrderedJson properties = OrderedJson::object();
  OrderedJson required = OrderedJson::array();
  for (const auto& c : channels) {
    std::string description = c.description.empty() ? c.name : c.description;
    description += " [" + c.unit + "]";
    // null stands for a non-finite value (JSON has no NaN or infinity).
    properties[c.name] = {{"type", {"number", "null"}}, {"description", description}};
    required.push_back(c.name);
  }
  const OrderedJson schema = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                       {"title", title},
                       {"type", "object"},
                       {"properties", properties},
                       {"required", required}};
  return schema.dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
}

McapWriter::McapWriter(std::vector<core::ChannelInfo> channels, McapOptions options)
    : channels_(std::move(channels)), options_(std::move(options)) {
  assert(!channels_.empty());
  for (const auto& c : channels_) {
    keys_.push_back(Json(c.name).dump(-1, ' ', false, Json::error_handler_t::replace) + ":");
  }
  std::string schema;
  le::U16(schema, kSchemaId);
  PutString(schema, options_.schema_name);
  PutString(schema, "jsonschema");
  PutString(schema, JsonSchema(channels_, options_.schema_name));
  schema_record_ = Record(kSchema, schema);

  std::string channel;
  le::U16(channel, kChannelId);
  le::U16(channel, kSchemaId);
  PutString(channel, options_.topic);
  PutString(channel, "json");
  PutStringMap(channel, {});
  channel_record_ = Record(kChannel, channel);
  if (options_.chunk_bytes == 0) options_.chunk_bytes = 1;
}

void McapWriter::Emit(const std::string& bytes, std::string& out) {
  if (in_data_) data_crc_ = Crc32(data_crc_, bytes);
  offset_ += bytes.size();
  out += bytes;
}

void McapWriter::Begin(std::string& out) {
  assert(!begun_);
  begun_ = true;
  Emit(std::string(kMagic, sizeof kMagic), out);
  std::string header;
  PutString(header, "");  // profile: none of the well-known ones (ros1, ros2) applies
  PutString(header, options_.library);
  Emit(Record(kHeader, header), out);
  if (!options_.metadata.empty()) {
    std::string metadata;
    PutString(metadata, "rollout");
    PutStringMap(metadata, options_.metadata);
    const std::string record = Record(kMetadata, metadata);
    metadata_offset_ = offset_;
    metadata_length_ = record.size();
    Emit(record, out);
  }
  // Schema and Channel precede every chunk that refers to them (specification, Chunk), so a
  // reader going front to back knows them before the first message.
  Emit(schema_record_, out);
  Emit(channel_record_, out);
}

void McapWriter::AddRows(const double* values, std::size_t rows, std::string& out) {
  assert(begun_ && !finished_);
  const std::size_t w = channels_.size();
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = values + r * w;
    message_.clear();
    message_ += '{';
    for (std::size_t c = 0; c < w; ++c) {
      if (c) message_ += ',';
      message_ += keys_[c];
      if (std::isfinite(row[c])) {
        // Shortest round-trip text (as FormatDouble), without a temporary string per value.
        char buf[32];
        const auto end = std::to_chars(buf, buf + sizeof buf, row[c]).ptr;
        message_.append(buf, end);
      } else {
        message_ += "null";
      }
    }
    message_ += '}';
    const std::uint64_t log_time = LogTimeNs(row[0]);

    if (chunk_index_.empty()) {
      chunk_start_ = chunk_end_ = log_time;
    } else {
      chunk_start_ = std::min(chunk_start_, log_time);
      chunk_end_ = std::max(chunk_end_, log_time);
    }
    if (message_count_ == 0) {
      start_time_ = end_time_ = log_time;
    } else {
      start_time_ = std::min(start_time_, log_time);
      end_time_ = std::max(end_time_, log_time);
    }
    chunk_index_.emplace_back(log_time, chunk_.size());
    le::U8(chunk_, kMessage);
    le::U64(chunk_, 2 + 4 + 8 + 8 + message_.size());
    le::U16(chunk_, kChannelId);
    // sequence: the row's position in this file (uint32; wraps past 2^32 rows, which the
    // specification allows for a counter).
    le::U32(chunk_, static_cast<std::uint32_t>(message_count_));
    le::U64(chunk_, log_time);  // log_time
    le::U64(chunk_, log_time);  // publish_time: the same simulated instant
    chunk_ += message_;
    ++message_count_;
    if (chunk_.size() >= options_.chunk_bytes) FlushChunk(out);
  }
}

void McapWriter::FlushChunk(std::string& out) {
  if (chunk_index_.empty()) return;
  ChunkIndexEntry e{};
  e.start_time = chunk_start_;
  e.end_time = chunk_end_;
  e.chunk_offset = offset_;
  e.records_size = chunk_.size();

  std::string head;
  le::U8(head, kChunk);
  le::U64(head, 8 + 8 + 8 + 4 + (4 + 0) + 8 + chunk_.size());
  le::U64(head, chunk_start_);
  le::U64(head, chunk_end_);
  le::U64(head, chunk_.size());                // uncompressed_size
  le::U32(head, Crc32(0, chunk_));             // uncompressed_crc
  PutString(head, "");                         // compression: none
  le::U64(head, chunk_.size());                // records: uint64 length-prefixed bytes
  Emit(head, out);
  Emit(chunk_, out);
  e.chunk_length = head.size() + chunk_.size();

  std::string index;
  le::U16(index, kChannelId);
  le::U32(index, static_cast<std::uint32_t>(chunk_index_.size() * 16));
  for (const auto& [time, offset] : chunk_index_) {
    le::U64(index, time);
    le::U64(index, offset);
  }
  e.message_index_offset = offset_;
  const std::string record = Record(kMessageIndex, index);
  e.message_index_length = record.size();
  Emit(record, out);

  chunks_.push_back(e);
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::Finish(std::string& out) {
  assert(begun_ && !finished_);
  finished_ = true;
  FlushChunk(out);
  std::string data_end;
  le::U32(data_end, data_crc_);  // covers the leading magic through the last data record
  in_data_ = false;
  Emit(Record(kDataEnd, data_end), out);

  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t opcode, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({opcode, summary_start + summary.size(), records.size()});
    summary += records;
  };
  group(kSchema, schema_record_);
  group(kChannel, channel_record_);

  std::string stats;
  le::U64(stats, message_count_);
  le::U16(stats, 1);                                                     // schema_count
  le::U32(stats, 1);                                                     // channel_count
  le::U32(stats, 0);                                                     // attachment_count
  le::U32(stats, options_.metadata.empty() ? 0 : 1);                     // metadata_count
  le::U32(stats, static_cast<std::uint32_t>(chunks_.size()));            // chunk_count
  le::U64(stats, start_time_);
  le::U64(stats, end_time_);
  PutChannelMap(stats, message_count_);
  group(kStatistics, Record(kStatistics, stats));

  if (!options_.metadata.empty()) {
    std::string index;
    le::U64(index, metadata_offset_);
    le::U64(index, metadata_length_);
    PutString(index, "rollout");
    group(kMetadataIndex, Record(kMetadataIndex, index));
  }

  std::string chunk_indexes;
  for (const auto& c : chunks_) {
    std::string ci;
    le::U64(ci, c.start_time);
    le::U64(ci, c.end_time);
    le::U64(ci, c.chunk_offset);
    le::U64(ci, c.chunk_length);
    PutChannelMap(ci, c.message_index_offset);
    le::U64(ci, c.message_index_length);
    PutString(ci, "");
    le::U64(ci, c.records_size);  // compressed_size (no compression)
    le::U64(ci, c.records_size);  // uncompressed_size
    chunk_indexes += Record(kChunkIndex, ci);
  }
  group(kChunkIndex, chunk_indexes);

  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    std::string so;
    le::U8(so, g.opcode);
    le::U64(so, g.start);
    le::U64(so, g.length);
    summary += Record(kSummaryOffset, so);
  }
  // Footer: summary_crc covers the summary and summary offset sections and the footer up to
  // (not including) the CRC itself.
  le::U8(summary, kFooter);
  le::U64(summary, 8 + 8 + 4);
  le::U64(summary, summary_start);
  le::U64(summary, summary_offset_start);
  le::U32(summary, Crc32(0, summary));
  summary.append(kMagic, sizeof kMagic);
  Emit(summary, out);
}

}  // namespace rollout::api
