#include "rollout/core/format.h"

#include <charconv>

namespace rollout::core {

std::string FormatNumber(double v, int digits) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}

}  // namespace rollout::core
