#include "rollout/api/arrow_stream_writer.h"

#include <algorithm>
#include <cassert>
#include <functional>
#include <string_view>

#include "le_bytes.h"

namespace rollout::api {
namespace {

// A minimal flatbuffer writer, by hand (no flatc, no flatbuffers library), enough for Arrow's
// Message.fbs and Schema.fbs. It writes front to back: a table, then the objects its offset
// fields point to, so every uoffset (unsigned, relative to the field holding it) points forward,
// as flatbuffers requires. Layout rules kept (flatbuffers' "internals" document):
//   - the buffer starts with the uoffset of the root table;
//   - a table starts with an soffset to its vtable (vtable = table - soffset); the vtable is
//     uint16 [vtable bytes, table inline bytes, field offsets by field id (0 = absent)];
//   - every scalar is aligned to its size from the buffer's start; tables start 8-aligned;
//   - strings: uint32 length, bytes, a NUL; vectors: uint32 count, then the elements (a vector
//     of 8-byte-aligned structs has its count 4 bytes before an 8-aligned address).
// The Arrow readers (C++'s flatbuffers verifier, the JavaScript reader) accept exactly this.
class FlatBufferWriter {
 public:
  using Child = std::function<std::size_t()>;  // writes an object, returns its position
  struct Field {
    int id = 0;
    int size = 0;             // 1, 2 or 8: a scalar; 4: a uoffset to `child`
    std::uint64_t bits = 0;   // the scalar's value (low `size` bytes)
    Child child;
  };
  static Field Scalar(int id, int size, std::uint64_t bits) { return Field{id, size, bits, {}}; }
  static Field Offset(int id, Child child) { return Field{id, 4, 0, std::move(child)}; }

  FlatBufferWriter() { le::U32(buf_, 0); }  // the root uoffset, patched by Finish

  std::size_t Table(const std::vector<Field>& fields) {
    int max_id = -1;
    for (const auto& f : fields) max_id = std::max(max_id, f.id);
    std::vector<std::uint16_t> slots(static_cast<std::size_t>(max_id + 1), 0);
    std::vector<std::size_t> at(fields.size());
    std::size_t cursor = 4;  // after the soffset
    for (int size : {8, 4, 2, 1}) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].size != size) continue;
        cursor = (cursor + static_cast<std::size_t>(size) - 1) / static_cast<std::size_t>(size) *
                 static_cast<std::size_t>(size);
        at[i] = cursor;
        slots[static_cast<std::size_t>(fields[i].id)] = static_cast<std::uint16_t>(cursor);
        cursor += static_cast<std::size_t>(size);
      }
    }
    Align(2);
    const std::size_t vtable = buf_.size();
    le::U16(buf_, static_cast<std::uint16_t>(4 + 2 * slots.size()));
    le::U16(buf_, static_cast<std::uint16_t>(cursor));
    for (std::uint16_t s : slots) le::U16(buf_, s);
    Align(8);
    const std::size_t table = buf_.size();
    le::I32(buf_, static_cast<std::int32_t>(table - vtable));
    buf_.resize(table + cursor, '\0');
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const Field& f = fields[i];
      if (f.size == 1) le::PutAt(buf_, table + at[i], static_cast<std::uint8_t>(f.bits));
      if (f.size == 2) le::PutAt(buf_, table + at[i], static_cast<std::uint16_t>(f.bits));
      if (f.size == 8) le::PutAt(buf_, table + at[i], f.bits);
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].size == 4) Patch(table + at[i], fields[i].child());
    }
    return table;
  }

  std::size_t String(std::string_view s) {
    Align(4);
    const std::size_t pos = buf_.size();
    le::U32(buf_, static_cast<std::uint32_t>(s.size()));
    buf_.append(s);
    buf_.push_back('\0');
    return pos;
  }

  // A vector of tables (uoffsets).
  std::size_t Vector(const std::vector<Child>& elements) {
    Align(4);
    const std::size_t pos = buf_.size();
    le::U32(buf_, static_cast<std::uint32_t>(elements.size()));
    buf_.resize(pos + 4 + 4 * elements.size(), '\0');
    for (std::size_t i = 0; i < elements.size(); ++i) Patch(pos + 4 + 4 * i, elements[i]());
    return pos;
  }

  // A vector of `count` structs of 8-byte alignment, given as their bytes.
  std::size_t StructVector(const std::string& bytes, std::size_t count) {
    Align(4);
    if (buf_.size() % 8 == 0) le::U32(buf_, 0);
    const std::size_t pos = buf_.size();
    le::U32(buf_, static_cast<std::uint32_t>(count));
    buf_ += bytes;
    return pos;
  }

  // The finished buffer, padded to a multiple of 8 bytes (IPC, Encapsulated message format).
  std::string Finish(std::size_t root) {
    Patch(0, root);
    Align(8);
    return std::move(buf_);
  }

 private:
  void Align(std::size_t n) {
    while (buf_.size() % n != 0) buf_.push_back('\0');
  }
  void Patch(std::size_t at, std::size_t target) {
    assert(target > at);
    le::PutAt(buf_, at, static_cast<std::uint32_t>(target - at));
  }
  std::string buf_;
};

using Fb = FlatBufferWriter;

// Message.fbs / Schema.fbs constants.
constexpr std::uint64_t kMetadataV5 = 4;            // MetadataVersion.V5
constexpr std::uint64_t kHeaderSchema = 1;          // MessageHeader.Schema
constexpr std::uint64_t kHeaderRecordBatch = 3;     // MessageHeader.RecordBatch
constexpr std::uint64_t kTypeFloatingPoint = 3;     // Type.FloatingPoint
constexpr std::uint64_t kPrecisionDouble = 2;       // Precision.DOUBLE
constexpr std::uint32_t kContinuation = 0xFFFFFFFF;

// KeyValue { key: string (0); value: string (1) }
Fb::Child KeyValues(Fb& fb, const std::vector<std::pair<std::string, std::string>>& kvs) {
  return [&fb, &kvs] {
    std::vector<Fb::Child> elements;
    for (const auto& kv : kvs) {
      elements.push_back([&fb, &kv] {
        return fb.Table({Fb::Offset(0, [&fb, &kv] { return fb.String(kv.first); }),
                         Fb::Offset(1, [&fb, &kv] { return fb.String(kv.second); })});
      });
    }
    return fb.Vector(elements);
  };
}

// Message { version: short (0); header_type: ubyte (1); header: table (2); bodyLength: long (3) }
std::string MessageBytes(Fb& fb, std::uint64_t header_type, const Fb::Child& header,
                         std::uint64_t body_length) {
  const std::size_t root = fb.Table({Fb::Scalar(0, 2, kMetadataV5),
                                     Fb::Scalar(1, 1, header_type), Fb::Offset(2, header),
                                     Fb::Scalar(3, 8, body_length)});
  return fb.Finish(root);
}

void PutMessage(std::string& out, const std::string& metadata) {
  le::U32(out, kContinuation);
  le::I32(out, static_cast<std::int32_t>(metadata.size()));
  out += metadata;
}

}  // namespace

ArrowStreamWriter::ArrowStreamWriter(std::vector<core::ChannelInfo> channels,
                                     ArrowOptions options)
    : channels_(std::move(channels)), options_(std::move(options)) {
  assert(!channels_.empty());
  if (options_.batch_rows == 0) options_.batch_rows = 1;
  columns_.resize(channels_.size());
}

void ArrowStreamWriter::Begin(std::string& out) {
  assert(!begun_);
  begun_ = true;
  Fb fb;
  std::vector<std::vector<std::pair<std::string, std::string>>> field_metadata;
  for (const auto& c : channels_) {
    field_metadata.push_back({{"unit", c.unit}, {"description", c.description}});
  }
  // Schema { endianness: short (0) = Little; fields: [Field] (1); custom_metadata (2) }
  // Field { name (0); nullable: bool (1); type_type: ubyte (2); type (3); children (5);
  //         custom_metadata (6) }   FloatingPoint { precision: short (0) }
  const Fb::Child schema = [&] {
    return fb.Table({Fb::Scalar(0, 2, 0),
                     Fb::Offset(1,
                                [&] {
                                  std::vector<Fb::Child> fields;
                                  for (std::size_t i = 0; i < channels_.size(); ++i) {
                                    fields.push_back([&, i] {
                                      return fb.Table(
                                          {Fb::Offset(0, [&, i] { return fb.String(channels_[i].name); }),
                                           Fb::Scalar(1, 1, 0),
                                           Fb::Scalar(2, 1, kTypeFloatingPoint),
                                           Fb::Offset(3, [&] {
                                             return fb.Table({Fb::Scalar(0, 2, kPrecisionDouble)});
                                           }),
                                           // Readers require the children vector, even empty.
                                           Fb::Offset(5, [&] { return fb.Vector({}); }),
                                           Fb::Offset(6, KeyValues(fb, field_metadata[i]))});
                                    });
                                  }
                                  return fb.Vector(fields);
                                }),
                     Fb::Offset(2, KeyValues(fb, options_.metadata))});
  };
  PutMessage(out, MessageBytes(fb, kHeaderSchema, schema, 0));
}

void ArrowStreamWriter::AddRows(const double* values, std::size_t rows, std::string& out) {
  assert(begun_ && !finished_);
  const std::size_t w = channels_.size();
  std::size_t r = 0;
  while (r < rows) {
    const std::size_t take = std::min(rows - r, options_.batch_rows - columns_[0].size());
    for (std::size_t c = 0; c < w; ++c) {
      auto& column = columns_[c];
      if (column.capacity() == 0) column.reserve(std::min<std::size_t>(options_.batch_rows, 4096));
      for (std::size_t k = 0; k < take; ++k) column.push_back(values[(r + k) * w + c]);
    }
    r += take;
    if (columns_[0].size() == options_.batch_rows) FlushBatch(out);
  }
}

void ArrowStreamWriter::FlushBatch(std::string& out) {
  const std::size_t n = columns_[0].size();
  if (n == 0) return;
  const std::size_t w = channels_.size();
  const std::uint64_t column_bytes = n * sizeof(double);
  // FieldNode { length: long; null_count: long }, Buffer { offset: long; length: long }: per
  // float64 column a validity buffer (empty: no nulls) and the values.
  std::string nodes, buffers;
  for (std::size_t c = 0; c < w; ++c) {
    le::U64(nodes, n);
    le::U64(nodes, 0);
    le::U64(buffers, c * column_bytes);
    le::U64(buffers, 0);
    le::U64(buffers, c * column_bytes);
    le::U64(buffers, column_bytes);
  }
  Fb fb;
  // RecordBatch { length: long (0); nodes: [FieldNode] (1); buffers: [Buffer] (2) }
  const Fb::Child batch = [&] {
    return fb.Table({Fb::Scalar(0, 8, n), Fb::Offset(1, [&] { return fb.StructVector(nodes, w); }),
                     Fb::Offset(2, [&] { return fb.StructVector(buffers, 2 * w); })});
  };
  PutMessage(out, MessageBytes(fb, kHeaderRecordBatch, batch, w * column_bytes));
  // The body: each column's values as they are in memory (8-byte multiples, so every buffer
  // stays 8-aligned).
  out.reserve(out.size() + w * column_bytes);
  for (auto& column : columns_) {
    out.append(reinterpret_cast<const char*>(column.data()), column_bytes);
    column.clear();
  }
  ++batches_;
}

void ArrowStreamWriter::Finish(std::string& out) {
  assert(begun_ && !finished_);
  finished_ = true;
  FlushBatch(out);
  // End of stream: the continuation marker and a zero metadata length.
  le::U32(out, kContinuation);
  le::U32(out, 0);
}

}  // namespace rollout::api
