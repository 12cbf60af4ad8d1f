#pragma once
// The API's timestamps ("2026-12-23T20:31:40.996Z", UTC with milliseconds) as milliseconds since
// the epoch, for tests that compare them.
#include <cstdio>
#include <ctime>
#include <string>

#include <catch2/catch.hpp>

namespace rollout::test {

inline long long UnixMsOfIso(const std::string& iso) {
  std::tm tm{};
  int ms = 0;
  REQUIRE(std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                      &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) == 7);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<long long>(timegm(&tm)) * 1000 + ms;
}

}  // namespace rollout::test
