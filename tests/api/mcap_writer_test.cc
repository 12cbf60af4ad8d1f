// The MCAP encoder, checked record by record against the specification (foxglove/mcap,
// docs/specification): the record chain from magic to magic, the CRCs (zlib's crc32, the
// specification's CRC-32), every index offset, and that streaming in batches changes nothing.
// The node test tests/interop/mcap.test.mjs reads the same output with @mcap/core.
#include <catch2/catch.hpp>

#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/api/mcap_writer.h"

using namespace rollout;

namespace {

const std::vector<core::ChannelInfo> kMcapChannels = {
    {"t", "s", "time"}, {"x", "m", "position"}, {"v", "m/s", "speed"}};

// rows x 3 values: t = i * dt, x = i^2 / 7, v: every 10th row NaN.
std::vector<double> McapTestRows(std::size_t rows, double dt = 1e-3) {
  std::vector<double> v(rows * 3);
  for (std::size_t i = 0; i < rows; ++i) {
    v[i * 3] = static_cast<double>(i) * dt;
    v[i * 3 + 1] = static_cast<double>(i * i) / 7.0;
    v[i * 3 + 2] = i % 10 == 3 ? std::nan("") : -static_cast<double>(i) / 3.0;
  }
  return v;
}

std::string McapEncode(const std::vector<double>& values, std::size_t batch, std::size_t chunk_bytes,
                       std::vector<std::pair<std::string, std::string>> metadata = {{"run", "r_1"}}) {
  api::McapOptions options;
  options.chunk_bytes = chunk_bytes;
  options.metadata = std::move(metadata);
  api::McapWriter w(kMcapChannels, options);
  std::string out;
  w.Begin(out);
  const std::size_t rows = values.size() / 3;
  for (std::size_t r = 0; r < rows; r += batch) {
    w.AddRows(values.data() + r * 3, std::min(batch, rows - r), out);
  }
  w.Finish(out);
  CHECK(w.bytes_written() == out.size());
  return out;
}

template <class T>
T McapRead(const std::string& b, std::size_t at) {
  REQUIRE(at + sizeof(T) <= b.size());
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

std::uint32_t McapCrc(const std::string& b, std::size_t from, std::size_t to) {
  return static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(b.data() + from), static_cast<uInt>(to - from)));
}

struct McapRecordAt {
  std::uint8_t opcode;
  std::size_t start, content, end;  // record start, content start, one past the end
};

// The records of [from, to), each checked to fit.
std::vector<McapRecordAt> McapRecords(const std::string& b, std::size_t from, std::size_t to) {
  std::vector<McapRecordAt> out;
  std::size_t at = from;
  while (at < to) {
    const auto op = McapRead<std::uint8_t>(b, at);
    const auto len = McapRead<std::uint64_t>(b, at + 1);
    REQUIRE(at + 9 + len <= to);
    out.push_back({op, at, at + 9, at + 9 + static_cast<std::size_t>(len)});
    at += 9 + static_cast<std::size_t>(len);
  }
  REQUIRE(at == to);
  return out;
}

const std::string kMcapMagic("\x89MCAP0\r\n", 8);

}  // namespace

TEST_CASE("MCAP: the records chain from magic to magic with valid CRCs and offsets", "[mcap]") {
  const auto values = McapTestRows(2000);
  const std::string b = McapEncode(values, 37, 8 * 1024);
  REQUIRE(b.substr(0, 8) == kMcapMagic);
  REQUIRE(b.substr(b.size() - 8) == kMcapMagic);

  // Footer: the last record before the magic, 1 + 8 + 20 bytes.
  const std::size_t footer = b.size() - 8 - 29;
  REQUIRE(McapRead<std::uint8_t>(b, footer) == 0x02);
  REQUIRE(McapRead<std::uint64_t>(b, footer + 1) == 20);
  const auto summary_start = McapRead<std::uint64_t>(b, footer + 9);
  const auto summary_offset_start = McapRead<std::uint64_t>(b, footer + 17);
  CHECK(McapRead<std::uint32_t>(b, footer + 25) == McapCrc(b, summary_start, footer + 25));

  // The data section: Header first, Data End last, chunks each followed by a message index.
  const auto data = McapRecords(b, 8, summary_start);
  REQUIRE(data.front().opcode == 0x01);
  REQUIRE(data.back().opcode == 0x0F);
  CHECK(McapRead<std::uint32_t>(b, data.back().content) == McapCrc(b, 0, data.back().start));
  std::map<std::size_t, McapRecordAt> by_start;
  std::size_t chunks = 0, messages = 0;
  double last_t = -1;
  for (std::size_t i = 0; i < data.size(); ++i) {
    by_start[data[i].start] = data[i];
    if (data[i].opcode != 0x06) continue;
    ++chunks;
    const std::size_t c = data[i].content;
    const auto start_time = McapRead<std::uint64_t>(b, c);
    const auto end_time = McapRead<std::uint64_t>(b, c + 8);
    const auto size = McapRead<std::uint64_t>(b, c + 16);
    const auto crc = McapRead<std::uint32_t>(b, c + 24);
    REQUIRE(McapRead<std::uint32_t>(b, c + 28) == 0);  // compression ""
    REQUIRE(McapRead<std::uint64_t>(b, c + 32) == size);
    const std::size_t records = c + 40;
    CHECK(crc == McapCrc(b, records, records + size));
    REQUIRE(records + size == data[i].end);
    // Every record inside is a Message of channel 1 whose JSON holds the row.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> index;
    for (const auto& m : McapRecords(b, records, records + size)) {
      REQUIRE(m.opcode == 0x05);
      REQUIRE(McapRead<std::uint16_t>(b, m.content) == 1);
      CHECK(McapRead<std::uint32_t>(b, m.content + 2) == messages);
      const auto log_time = McapRead<std::uint64_t>(b, m.content + 6);
      CHECK(McapRead<std::uint64_t>(b, m.content + 14) == log_time);
      CHECK(log_time >= start_time);
      CHECK(log_time <= end_time);
      const auto json = api::Json::parse(b.substr(m.content + 22, m.end - m.content - 22));
      const double* row = values.data() + messages * 3;
      CHECK(json.at("t").get<double>() == row[0]);
      CHECK(json.at("x").get<double>() == row[1]);
      if (std::isnan(row[2])) {
        CHECK(json.at("v").is_null());
      } else {
        CHECK(json.at("v").get<double>() == row[2]);
      }
      CHECK(row[0] > last_t);
      last_t = row[0];
      index.emplace_back(log_time, m.start - records);
      ++messages;
    }
    // The message index right after the chunk lists every message: (log_time, offset in records).
    REQUIRE(i + 1 < data.size());
    const McapRecordAt& mi = data[i + 1];
    REQUIRE(mi.opcode == 0x07);
    REQUIRE(McapRead<std::uint16_t>(b, mi.content) == 1);
    REQUIRE(McapRead<std::uint32_t>(b, mi.content + 2) == index.size() * 16);
    for (std::size_t k = 0; k < index.size(); ++k) {
      CHECK(McapRead<std::uint64_t>(b, mi.content + 6 + 16 * k) == index[k].first);
      CHECK(McapRead<std::uint64_t>(b, mi.content + 14 + 16 * k) == index[k].second);
    }
  }
  CHECK(messages == 2000);
  CHECK(chunks > 5);

  // The summary: groups by opcode, each listed by a Summary Offset; the chunk indexes point at
  // the chunks and their message indexes.
  const auto summary = McapRecords(b, summary_start, summary_offset_start);
  const auto offsets = McapRecords(b, summary_offset_start, footer);
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;
  for (const auto& so : offsets) {
    REQUIRE(so.opcode == 0x0E);
    groups[McapRead<std::uint8_t>(b, so.content)] = {McapRead<std::uint64_t>(b, so.content + 1),
                                                     McapRead<std::uint64_t>(b, so.content + 9)};
  }
  std::map<std::uint8_t, std::uint64_t> group_bytes;
  std::size_t chunk_indexes = 0;
  for (const auto& r : summary) {
    auto g = groups.find(r.opcode);
    REQUIRE(g != groups.end());
    CHECK(r.start >= g->second.first);
    CHECK(r.end <= g->second.first + g->second.second);
    group_bytes[r.opcode] += r.end - r.start;
    if (r.opcode == 0x0B) {  // Statistics
      CHECK(McapRead<std::uint64_t>(b, r.content) == 2000);
      CHECK(McapRead<std::uint32_t>(b, r.content + 22) == chunks);
      CHECK(McapRead<std::uint64_t>(b, r.content + 26) == 0);
      CHECK(McapRead<std::uint64_t>(b, r.content + 34) == 1'999'000'000);
    }
    if (r.opcode == 0x08) {  // Chunk Index
      ++chunk_indexes;
      const auto chunk_start = McapRead<std::uint64_t>(b, r.content + 16);
      const auto chunk_length = McapRead<std::uint64_t>(b, r.content + 24);
      REQUIRE(by_start.count(chunk_start) == 1);
      CHECK(by_start[chunk_start].opcode == 0x06);
      CHECK(by_start[chunk_start].end - chunk_start == chunk_length);
      REQUIRE(McapRead<std::uint32_t>(b, r.content + 32) == 10);
      CHECK(McapRead<std::uint16_t>(b, r.content + 36) == 1);
      const auto mi_offset = McapRead<std::uint64_t>(b, r.content + 38);
      CHECK(mi_offset == chunk_start + chunk_length);
      CHECK(by_start[mi_offset].opcode == 0x07);
      CHECK(McapRead<std::uint64_t>(b, r.content + 46) == by_start[mi_offset].end - mi_offset);
    }
    if (r.opcode == 0x0D) {  // Metadata Index -> the Metadata record
      const auto at = McapRead<std::uint64_t>(b, r.content);
      REQUIRE(by_start.count(at) == 1);
      CHECK(by_start[at].opcode == 0x0C);
      CHECK(by_start[at].end - at == McapRead<std::uint64_t>(b, r.content + 8));
    }
  }
  CHECK(chunk_indexes == chunks);
  for (const auto& [op, g] : groups) CHECK(group_bytes[op] == g.second);
  for (std::uint8_t op : {0x03, 0x04, 0x08, 0x0B, 0x0D}) CHECK(groups.count(op) == 1);
}

TEST_CASE("MCAP: writing in batches of any size gives the same bytes as one call", "[mcap]") {
  const auto values = McapTestRows(1500);
  const std::string whole = McapEncode(values, 1500, 4096);
  for (std::size_t batch : {1, 7, 64, 1499}) {
    INFO("batch " << batch);
    CHECK(McapEncode(values, batch, 4096) == whole);
  }
}

TEST_CASE("MCAP: an empty run is a valid file with zero messages and no chunk", "[mcap]") {
  const std::string b = McapEncode({}, 1, 4096, {});
  REQUIRE(b.substr(0, 8) == kMcapMagic);
  REQUIRE(b.substr(b.size() - 8) == kMcapMagic);
  const std::size_t footer = b.size() - 8 - 29;
  const auto summary_start = McapRead<std::uint64_t>(b, footer + 9);
  std::vector<std::uint8_t> ops;
  for (const auto& r : McapRecords(b, 8, summary_start)) ops.push_back(r.opcode);
  CHECK(ops == std::vector<std::uint8_t>{0x01, 0x03, 0x04, 0x0F});
  for (const auto& r : McapRecords(b, summary_start, McapRead<std::uint64_t>(b, footer + 17))) {
    CHECK(r.opcode != 0x08);
    if (r.opcode == 0x0B) CHECK(McapRead<std::uint64_t>(b, r.content) == 0);
  }
}

TEST_CASE("MCAP: log time is t in ns rounded, 0 for negative or NaN t, saturated beyond 2^64", "[mcap]") {
  CHECK(api::McapWriter::LogTimeNs(0.0) == 0);
  CHECK(api::McapWriter::LogTimeNs(1e-3) == 1'000'000);
  CHECK(api::McapWriter::LogTimeNs(25.0) == 25'000'000'000ULL);
  // 0.1 s is 0.1000000000000000055 s as a double: rounding gives exactly 10^8 ns.
  CHECK(api::McapWriter::LogTimeNs(0.1) == 100'000'000);
  CHECK(api::McapWriter::LogTimeNs(-1.0) == 0);
  CHECK(api::McapWriter::LogTimeNs(std::nan("")) == 0);
  CHECK(api::McapWriter::LogTimeNs(std::numeric_limits<double>::infinity()) == UINT64_MAX);
  CHECK(api::McapWriter::LogTimeNs(1e12) == UINT64_MAX);
}

TEST_CASE("MCAP: the JSON Schema lists the channels in order with their units", "[mcap]") {
  const auto schema = nlohmann::ordered_json::parse(api::McapWriter::JsonSchema(kMcapChannels, "S"));
  CHECK(schema.at("title") == "S");
  std::vector<std::string> names;
  for (const auto& [k, v] : schema.at("properties").items()) names.push_back(k);
  CHECK(names == std::vector<std::string>{"t", "x", "v"});
  CHECK(schema["properties"]["v"]["description"] == "speed [m/s]");
  CHECK(schema["properties"]["x"]["type"] == nlohmann::ordered_json({"number", "null"}));
}
