#include "server/store/run_store.h"

#include <charconv>

namespace rollout::server {

// The cursor is the seq of the last run of a page, behind a version prefix; clients treat it as
// opaque, and anything else is refused.
std::string EncodeCursor(std::int64_t before_seq) { return "c1." + std::to_string(before_seq); }

std::optional<std::int64_t> DecodeCursor(const std::string& cursor) {
  constexpr std::string_view kPrefix = "c1.";
  if (cursor.size() <= kPrefix.size() || cursor.size() > 24 ||
      cursor.compare(0, kPrefix.size(), kPrefix) != 0) {
    return std::nullopt;
  }
  const char* b = cursor.data() + kPrefix.size();
  const char* e = cursor.data() + cursor.size();
  if (*b < '1' || *b > '9') return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || v <= 0) return std::nullopt;
  return v;
}

}  // namespace rollout::server
