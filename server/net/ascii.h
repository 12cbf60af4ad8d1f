#pragma once
// ASCII case-insensitive comparison, for the HTTP tokens that RFC 9110 makes case-insensitive
// (auth schemes, URI schemes and hosts, content codings).
#include <cstddef>
#include <string_view>

namespace rollout::server::net {

inline bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const unsigned char x = static_cast<unsigned char>(a[i]);
    const unsigned char y = static_cast<unsigned char>(b[i]);
    const unsigned char lx = (x >= 'A' && x <= 'Z') ? static_cast<unsigned char>(x + 32) : x;
    const unsigned char ly = (y >= 'A' && y <= 'Z') ? static_cast<unsigned char>(y + 32) : y;
    if (lx != ly) return false;
  }
  return true;
}

}  // namespace rollout::server::net
