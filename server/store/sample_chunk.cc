#include "server/store/sample_chunk.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <numeric>

#include "server/store/store_arguments.h"

namespace rollout::server {

std::int64_t ChunkCrc(const void* data, std::size_t bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  // zlib takes uInt lengths: feed a (theoretical) blob over 4 GiB in pieces.
  while (bytes > 0) {
    const uInt n = static_cast<uInt>(std::min<std::size_t>(bytes, 1u << 30));
    crc = crc32(crc, p, n);
    p += n;
    bytes -= n;
  }
  return static_cast<std::int64_t>(crc);
}

std::string ChunkRangeCondition(const SampleRange& range) {
  std::string sql = "first_idx < :end AND first_idx + n_rows > :begin";
  if (range.t_from) sql += " AND t_last >= :from";
  if (range.t_to) sql += " AND t_first <= :to";
  return sql;
}

std::optional<ChunkProblem> SelectChunkRows(const StoredChunk& chunk, const SampleRange& range,
                                            const std::string& run_id, SampleRows& out,
                                            std::vector<double>& scratch) {
  const std::int64_t first = chunk.first;
  const std::int64_t n = chunk.rows;
  const int width = chunk.width;
  if (width <= 0 || n <= 0 ||
      static_cast<std::int64_t>(chunk.bytes) != n * width * static_cast<std::int64_t>(sizeof(double))) {
    const std::string problem = "sample chunk " + std::to_string(first) + " of run " + run_id +
                                " has the wrong size (" + std::to_string(chunk.bytes) +
                                " bytes for " + std::to_string(n) + " rows of " +
                                std::to_string(width) + " values)";
    return ChunkProblem{ServiceError::Internal(problem), true};
  }
  // The checksum before any byte is used: a damaged chunk is an error, never numbers. The chunk
  // is named by its first row index.
  if (chunk.checked && (!chunk.crc || *chunk.crc != ChunkCrc(chunk.data, chunk.bytes))) {
    const std::string problem = "sample chunk " + std::to_string(first) + " of run " + run_id +
                                " failed its checksum (rows " + std::to_string(first) + ".." +
                                std::to_string(first + n - 1) + "; the database file is damaged)";
    return ChunkProblem{ServiceError::Internal(problem), true};
  }
  for (int c : range.columns) {
    if (c < 0 || c >= width) {
      return ChunkProblem{
          ServiceError::Internal("store: column " + std::to_string(c) + " out of range"), false};
    }
  }
  out.width = range.columns.empty() ? width : static_cast<int>(range.columns.size());
  // No time filter, no decimation, every column: the rows of a chunk inside the index range are
  // one contiguous block of its bytes, copied at once (BENCHMARKS.md, Store).
  const bool whole_rows = !range.t_from && !range.t_to && range.every == 1 && range.columns.empty();
  if (whole_rows) {
    const std::int64_t lo = std::max(first, range.begin_index);
    const std::int64_t hi = std::min(first + n, range.end_index);
    if (hi <= lo) return std::nullopt;
    const std::int64_t values = (hi - lo) * width;
    if (static_cast<std::int64_t>(out.values.size()) + values > range.max_values) {
      return ChunkProblem{SelectionTooLarge(range), false};
    }
    const size_t at = out.values.size();
    out.values.resize(at + static_cast<size_t>(values));
    // memcpy, not a cast of the bytes to double*: neither database promises their alignment.
    std::memcpy(out.values.data() + at,
                static_cast<const char*>(chunk.data) +
                    static_cast<size_t>((lo - first) * width) * sizeof(double),
                static_cast<size_t>(values) * sizeof(double));
    const size_t first_row = out.indices.size();
    out.indices.resize(first_row + static_cast<size_t>(hi - lo));
    std::iota(out.indices.begin() + static_cast<std::ptrdiff_t>(first_row), out.indices.end(), lo);
    return std::nullopt;
  }
  scratch.resize(static_cast<size_t>(n * width));
  std::memcpy(scratch.data(), chunk.data, chunk.bytes);
  for (std::int64_t r = 0; r < n; ++r) {
    const std::int64_t index = first + r;
    if (index < range.begin_index || index >= range.end_index) continue;
    if (index % range.every != 0) continue;
    const double* row = scratch.data() + r * width;
    if (range.t_from && row[0] < *range.t_from) continue;
    if (range.t_to && row[0] > *range.t_to) continue;
    if (static_cast<std::int64_t>(out.values.size()) + out.width > range.max_values) {
      return ChunkProblem{SelectionTooLarge(range), false};
    }
    out.indices.push_back(index);
    if (range.columns.empty()) {
      out.values.insert(out.values.end(), row, row + width);
    } else {
      for (int c : range.columns) out.values.push_back(row[c]);
    }
  }
  return std::nullopt;
}

}  // namespace rollout::server
