#pragma once
// Little-endian appenders for the binary encoders (MCAP: "Multi-byte integers are serialized
// using little-endian byte order"; Arrow IPC and flatbuffers likewise).
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace rollout::api::le {

static_assert(std::endian::native == std::endian::little,
              "the encoders copy doubles and integers as they are in memory");

template <class T>
inline void Put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}
inline void U8(std::string& out, std::uint8_t v) { out.push_back(static_cast<char>(v)); }
inline void U16(std::string& out, std::uint16_t v) { Put(out, v); }
inline void U32(std::string& out, std::uint32_t v) { Put(out, v); }
inline void U64(std::string& out, std::uint64_t v) { Put(out, v); }
inline void I32(std::string& out, std::int32_t v) { Put(out, v); }

// Overwrites sizeof(T) bytes at `pos` (a placeholder appended earlier).
template <class T>
inline void PutAt(std::string& out, std::size_t pos, T v) {
  std::memcpy(out.data() + pos, &v, sizeof(T));
}

}  // namespace rollout::api::le
