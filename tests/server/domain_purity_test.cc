// The server's domain is typed (issue: JSON lives only at the edges): no header under
// server/jobs, server/stream or server/store includes nlohmann or anything of api/, so the wire
// formats stay in api/, server/codec and server/handlers. This test reads the source tree.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "rollout_build_paths.h"

namespace fs = std::filesystem;

TEST_CASE("no header of the server's domain includes JSON or the API layer", "[purity]") {
  const std::regex forbidden(R"(^\s*#\s*include\s*[<"](nlohmann/.*|rollout/api/.*)[>"])");
  int headers = 0;
  for (const char* dir : {"server/jobs", "server/stream", "server/store", "server/metrics"}) {
    for (const auto& entry : fs::recursive_directory_iterator(fs::path(ROLLOUT_SOURCE_DIR) / dir)) {
      if (!entry.is_regular_file() || entry.path().extension() != ".h") continue;
      ++headers;
      std::ifstream in(entry.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        INFO(entry.path().string() << ":" << n << ": " << line);
        CHECK_FALSE(std::regex_search(line, forbidden));
      }
    }
  }
  CHECK(headers > 10);
}
