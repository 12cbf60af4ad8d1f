// The core computes and never talks (STYLE.md 2): no header of core/ or its sources includes
// I/O, threading, clocks, logging, JSON or SQL. This test reads the source tree.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include "rollout_build_paths.h"

namespace fs = std::filesystem;

TEST_CASE("nothing under core/ includes I/O, threads, clocks, logging, JSON or SQL", "[purity]") {
  const std::regex forbidden(
      R"(^\s*#\s*include\s*[<"](iostream|fstream|sstream|istream|ostream|cstdio|stdio\.h|thread|mutex|condition_variable|future|chrono|ctime|filesystem|spdlog/.*|nlohmann/.*|sqlite3\.h|SQLiteCpp/.*|boost/asio.*|boost/beast.*)[>"])");
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(ROLLOUT_SOURCE_DIR) / "core")) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension();
    if (ext != ".h" && ext != ".cc") continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      INFO(entry.path().string() << ":" << n << ": " << line);
      CHECK_FALSE(std::regex_search(line, forbidden));
    }
  }
  CHECK(files > 10);
}
