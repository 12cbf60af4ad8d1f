// The Arrow IPC stream encoder, checked against the IPC specification (Encapsulated message
// format, Message.fbs, Schema.fbs) with a small flatbuffer reader written here: framing and
// padding, the flatbuffers' alignment, the schema's fields and metadata, the record batches'
// nodes and buffers, the body bit for bit, and that streaming in batches changes nothing. The
// node test tests/interop/arrow.test.mjs reads the same output with apache-arrow.
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "rollout/api/arrow_stream_writer.h"

using namespace rollout;

namespace {

template <class T>
T ArrowRead(const std::string& b, std::size_t at) {
  REQUIRE(at + sizeof(T) <= b.size());
  // A flatbuffer scalar is aligned to its size from the buffer's start (which the stream keeps
  // 8-aligned): a misaligned one would be rejected by Arrow C++'s flatbuffer verifier.
  CHECK(at % sizeof(T) == 0);
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

// A read-only view of one flatbuffer table in `buf` (the message's metadata bytes).
struct ArrowFbTable {
  const std::string* buf;
  std::size_t pos;

  std::size_t FieldPos(int id) const {
    const std::size_t vtable = pos - static_cast<std::size_t>(ArrowRead<std::int32_t>(*buf, pos));
    const auto vt_bytes = ArrowRead<std::uint16_t>(*buf, vtable);
    const std::size_t slot = 4 + 2 * static_cast<std::size_t>(id);
    if (slot >= vt_bytes) return 0;
    const auto off = ArrowRead<std::uint16_t>(*buf, vtable + slot);
    return off == 0 ? 0 : pos + off;
  }
  bool Has(int id) const { return FieldPos(id) != 0; }
  template <class T>
  T Scalar(int id) const {
    const std::size_t at = FieldPos(id);
    REQUIRE(at != 0);
    return ArrowRead<T>(*buf, at);
  }
  std::size_t Deref(int id) const {
    const std::size_t at = FieldPos(id);
    REQUIRE(at != 0);
    return at + ArrowRead<std::uint32_t>(*buf, at);
  }
  ArrowFbTable Table(int id) const { return {buf, Deref(id)}; }
  std::string String(int id) const {
    const std::size_t at = Deref(id);
    const auto n = ArrowRead<std::uint32_t>(*buf, at);
    REQUIRE(buf->at(at + 4 + n) == '\0');
    return buf->substr(at + 4, n);
  }
  std::uint32_t VectorSize(int id) const { return ArrowRead<std::uint32_t>(*buf, Deref(id)); }
  ArrowFbTable VectorTable(int id, std::size_t i) const {
    const std::size_t at = Deref(id) + 4 + 4 * i;
    return {buf, at + ArrowRead<std::uint32_t>(*buf, at)};
  }
  std::int64_t VectorStructLong(int id, std::size_t struct_bytes, std::size_t i, std::size_t k) const {
    return ArrowRead<std::int64_t>(*buf, Deref(id) + 4 + struct_bytes * i + 8 * k);
  }
};

struct ArrowMessage {
  std::string metadata;  // the flatbuffer (own copy, so offsets are from its start)
  std::string body;
  ArrowFbTable root() const {
    return {&metadata, ArrowRead<std::uint32_t>(metadata, 0)};
  }
};

// Splits a stream into its messages; checks the framing and the end-of-stream marker.
std::vector<ArrowMessage> ArrowMessages(const std::string& b) {
  std::vector<ArrowMessage> out;
  std::size_t at = 0;
  for (;;) {
    REQUIRE(at + 8 <= b.size());
    REQUIRE(at % 8 == 0);
    std::uint32_t marker;
    std::int32_t len;
    std::memcpy(&marker, b.data() + at, 4);
    std::memcpy(&len, b.data() + at + 4, 4);
    REQUIRE(marker == 0xFFFFFFFF);
    if (len == 0) {
      REQUIRE(at + 8 == b.size());  // end of stream, nothing after it
      return out;
    }
    REQUIRE(len % 8 == 0);
    ArrowMessage m;
    m.metadata = b.substr(at + 8, static_cast<std::size_t>(len));
    const auto body = m.root().Scalar<std::int64_t>(3);
    REQUIRE(body % 8 == 0);
    m.body = b.substr(at + 8 + static_cast<std::size_t>(len), static_cast<std::size_t>(body));
    at += 8 + static_cast<std::size_t>(len) + static_cast<std::size_t>(body);
    out.push_back(std::move(m));
  }
}

const std::vector<core::ChannelInfo> kArrowChannels = {
    {"t", "s", "time"}, {"q", "rad", "angle"}, {"z", "1", "odd values"}};

std::vector<double> ArrowTestRows(std::size_t rows) {
  const double odd[] = {-0.0, std::bit_cast<double>(std::uint64_t{0x7ff0000000000001}),
                        std::bit_cast<double>(std::uint64_t{0xfff8000000abcdef}),
                        std::numeric_limits<double>::denorm_min(),
                        -std::numeric_limits<double>::infinity()};
  std::vector<double> v(rows * 3);
  for (std::size_t i = 0; i < rows; ++i) {
    v[i * 3] = static_cast<double>(i) * 0.01;
    v[i * 3 + 1] = std::cos(static_cast<double>(i));
    v[i * 3 + 2] = odd[i % 5];
  }
  return v;
}

std::string ArrowEncode(const std::vector<double>& values, std::size_t add_batch,
                        std::size_t batch_rows) {
  api::ArrowStreamWriter w(kArrowChannels,
                           {{{"run", "r_9"}, {"params", R"({"a":1})"}}, batch_rows});
  std::string out;
  w.Begin(out);
  const std::size_t rows = values.size() / 3;
  for (std::size_t r = 0; r < rows; r += add_batch) {
    w.AddRows(values.data() + r * 3, std::min(add_batch, rows - r), out);
  }
  w.Finish(out);
  return out;
}

}  // namespace

TEST_CASE("Arrow stream: the schema message names float64 fields with units and run metadata", "[arrow]") {
  const auto messages = ArrowMessages(ArrowEncode(ArrowTestRows(10), 10, 100));
  REQUIRE(messages.size() == 2);
  const ArrowFbTable msg = messages[0].root();
  CHECK(msg.Scalar<std::int16_t>(0) == 4);   // MetadataVersion V5
  CHECK(msg.Scalar<std::uint8_t>(1) == 1);   // MessageHeader Schema
  CHECK(messages[0].body.empty());
  const ArrowFbTable schema = msg.Table(2);
  CHECK(schema.Scalar<std::int16_t>(0) == 0);  // little endian
  REQUIRE(schema.VectorSize(1) == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const ArrowFbTable field = schema.VectorTable(1, i);
    CHECK(field.String(0) == kArrowChannels[i].name);
    CHECK(field.Scalar<std::uint8_t>(1) == 0);  // not nullable
    CHECK(field.Scalar<std::uint8_t>(2) == 3);  // Type FloatingPoint
    CHECK(field.Table(3).Scalar<std::int16_t>(0) == 2);  // DOUBLE
    CHECK(field.VectorSize(5) == 0);  // no children, but the vector is there
    REQUIRE(field.VectorSize(6) == 2);
    CHECK(field.VectorTable(6, 0).String(0) == "unit");
    CHECK(field.VectorTable(6, 0).String(1) == kArrowChannels[i].unit);
    CHECK(field.VectorTable(6, 1).String(0) == "description");
    CHECK(field.VectorTable(6, 1).String(1) == kArrowChannels[i].description);
  }
  REQUIRE(schema.VectorSize(2) == 2);
  CHECK(schema.VectorTable(2, 1).String(0) == "params");
  CHECK(schema.VectorTable(2, 1).String(1) == R"({"a":1})");
}

TEST_CASE("Arrow stream: record batches hold the columns bit for bit", "[arrow]") {
  const auto values = ArrowTestRows(250);
  const auto messages = ArrowMessages(ArrowEncode(values, 250, 100));
  REQUIRE(messages.size() == 4);  // schema + 100 + 100 + 50 rows
  std::size_t row0 = 0;
  for (std::size_t m = 1; m < messages.size(); ++m) {
    const ArrowFbTable msg = messages[m].root();
    CHECK(msg.Scalar<std::int16_t>(0) == 4);
    REQUIRE(msg.Scalar<std::uint8_t>(1) == 3);  // MessageHeader RecordBatch
    const ArrowFbTable batch = msg.Table(2);
    const auto n = static_cast<std::size_t>(batch.Scalar<std::int64_t>(0));
    CHECK(n == (m < 3 ? 100u : 50u));
    REQUIRE(batch.VectorSize(1) == 3);  // one FieldNode per column
    REQUIRE(batch.VectorSize(2) == 6);  // validity + values per column
    CHECK(messages[m].body.size() == 3 * n * 8);
    for (std::size_t c = 0; c < 3; ++c) {
      CHECK(batch.VectorStructLong(1, 16, c, 0) == static_cast<std::int64_t>(n));
      CHECK(batch.VectorStructLong(1, 16, c, 1) == 0);        // null_count
      CHECK(batch.VectorStructLong(2, 16, 2 * c, 1) == 0);    // no validity bitmap
      const auto offset = static_cast<std::size_t>(batch.VectorStructLong(2, 16, 2 * c + 1, 0));
      const auto length = static_cast<std::size_t>(batch.VectorStructLong(2, 16, 2 * c + 1, 1));
      REQUIRE(length == n * 8);
      CHECK(offset % 8 == 0);
      for (std::size_t r = 0; r < n; ++r) {
        std::uint64_t got, want;
        std::memcpy(&got, messages[m].body.data() + offset + r * 8, 8);
        std::memcpy(&want, &values[(row0 + r) * 3 + c], 8);
        REQUIRE(got == want);
      }
    }
    row0 += n;
  }
  CHECK(row0 == 250);
}

TEST_CASE("Arrow stream: adding rows in any batches gives the same bytes", "[arrow]") {
  const auto values = ArrowTestRows(1000);
  const std::string whole = ArrowEncode(values, 1000, 128);
  for (std::size_t add : {1, 3, 127, 128, 129, 999}) {
    INFO("rows per call " << add);
    CHECK(ArrowEncode(values, add, 128) == whole);
  }
}

TEST_CASE("Arrow stream: no rows is a schema and the end-of-stream marker", "[arrow]") {
  const std::string b = ArrowEncode({}, 1, 100);
  const auto messages = ArrowMessages(b);
  CHECK(messages.size() == 1);
  CHECK(b.substr(b.size() - 8) == std::string("\xFF\xFF\xFF\xFF\0\0\0\0", 8));
}
