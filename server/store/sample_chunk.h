#pragma once
// The sample chunk format every store writes (API.md, Storage): one chunk per appended batch, a
// row (run, first_idx, n_rows, width, t_first, t_last, data, crc) where `data` is the n_rows x
// width values as native doubles, row-major (bit-exact: -0.0, denormals and NaN payloads survive),
// and `crc` the CRC-32 (zlib, ISO 3309) of data's bytes, checked before any byte is used: a
// database verifies its own pages, not the bytes of a payload, so a flipped bit would otherwise
// be served as a wrong number.
//
// A store's query selects the chunks that may hold rows of a SampleRange (the SQL condition
// below, the same in SQLite and PostgreSQL), then hands each to SelectChunkRows in first_idx order.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/store/run_store.h"

namespace rollout::server {

// CRC-32 of a chunk's bytes (zlib's crc32).
std::int64_t ChunkCrc(const void* data, std::size_t bytes);

// The chunks that can hold rows of the range, with named parameters :begin, :end and, if the
// range has them, :from and :to (a store binds them in its own syntax).
std::string ChunkRangeCondition(const SampleRange& range);

// One chunk as read from the database. `data` need not be aligned.
struct StoredChunk {
  std::int64_t first = 0;  // first_idx
  std::int64_t rows = 0;   // n_rows
  int width = 0;
  const void* data = nullptr;
  std::size_t bytes = 0;
  std::optional<std::int64_t> crc;  // nullopt: a chunk written before checksums existed
  bool checked = true;              // false: the store's schema has no crc column yet
};

// Why a chunk could not be used. `damage`: the database holds wrong bytes (a chunk of the wrong
// size or failing its checksum); the store remembers it for its health report.
struct ChunkProblem {
  ServiceError error;
  bool damage = false;
};

// Appends the rows of `chunk` that `range` selects to `out` (after checking its size and
// checksum); `scratch` is reused between calls. `run_id` names the run in messages.
std::optional<ChunkProblem> SelectChunkRows(const StoredChunk& chunk, const SampleRange& range,
                                            const std::string& run_id, SampleRows& out,
                                            std::vector<double>& scratch);

}  // namespace rollout::server
