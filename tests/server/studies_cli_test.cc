// `rollout study` (server/cli/study_command.h), the real binary: a unicycle t_f grid arrives at
// its target at t_f for every start, twice bit-identically, and the members CSV has the
// documented columns; a bad spec exits 2 naming the pointer.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "rollout/api/codec.h"
#include "rollout_build_paths.h"
#include "temp_dir.h"

namespace {

struct CliResult {
  int exit_code = -1;
  std::string out;
};

// Runs the rollout CLI with `args` (stderr discarded) and captures stdout.
CliResult RunRolloutCli(const std::string& args) {
  const std::string binary = std::string(ROLLOUT_BINARY_DIR) + "/server/rollout";
  REQUIRE(std::filesystem::exists(binary));
  const std::string cmd = binary + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  CliResult r;
  char buf[65536];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("rollout study: a t_f grid of circle starts arrives at t_f, twice identically",
          "[cli][study]") {
  rollout::test::TempDir dir;
  dir.Write("spec.json", R"({"scenario":"unicycle.circle_start","keep":"summary",
      "vary":{"grid":[{"param":"t_f","values":[1,2,3]},
                      {"param":"start_angle_deg","range":{"from":0,"to":330,"steps":12}}]}})");
  const CliResult a = RunRolloutCli("study " + dir.file("spec.json") + " --json --jobs 2 --csv " +
                                    dir.file("members.csv"));
  REQUIRE(a.exit_code == 0);
  const auto j = rollout::api::Json::parse(a.out);
  CHECK(j["members"] == 36);
  CHECK(j["counts"]["succeeded"] == 36);
  REQUIRE(j["rows"].size() == 36);
  for (int i = 0; i < 36; ++i) {
    const auto& row = j["rows"][i];
    INFO("member " << i);
    CHECK(row["member"] == i);
    const double t_f = 1.0 + i / 12;  // row-major: t_f is the first axis
    CHECK(row["varied"]["t_f"].get<double>() == t_f);
    CHECK(row["varied"]["start_angle_deg"].get<double>() == 30.0 * (i % 12));
    // The TBG law arrives at t_f (tbg-arm-unicycle.md section 5.5): the distance to the target
    // at t_f is the integrator's tolerance scale (abs = rel = 1e-10 on r0 = 10 m), well under
    // 1e-9 m; the run lasts 1.2 t_f (the default duration).
    CHECK(row["summary"]["arrival_error"].get<double>() < 1e-9);
    CHECK(row["summary"]["t_f_reached_count"].get<double>() == 1.0);
    CHECK(row["summary"]["end_t"].get<double>() == Approx(1.2 * t_f).epsilon(1e-12));
  }
  CHECK(j["summary"]["arrival_error"]["count"] == 36);
  CHECK(j["summary"]["arrival_error"]["unit"] == "m");
  CHECK(j["varied"] == rollout::api::Json::parse(
                           R"([{"name":"t_f","unit":"s"},{"name":"start_angle_deg","unit":"deg"}])"));

  // Determinism: the same spec on one thread gives the same summaries, bit for bit.
  const CliResult b = RunRolloutCli("study " + dir.file("spec.json") + " --json --jobs 1");
  REQUIRE(b.exit_code == 0);
  CHECK(rollout::api::Json::parse(b.out)["rows"] == j["rows"]);

  const std::string csv = ReadWholeFile(dir.file("members.csv"));
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  CHECK(line.rfind("# rollout study of unicycle.circle_start: 36 members", 0) == 0);
  std::getline(lines, line);
  CHECK(line.rfind("# units: t_f=s, start_angle_deg=deg, end_t=s", 0) == 0);
  std::getline(lines, line);
  CHECK(line.rfind("member,run_id,status,t_f,start_angle_deg,end_t,", 0) == 0);
  int data_lines = 0;
  while (std::getline(lines, line)) {
    CHECK(line.find('#') == std::string::npos);
    ++data_lines;
  }
  CHECK(data_lines == 36);
}

TEST_CASE("rollout study: a bad spec exits 2 naming the pointer", "[cli][study]") {
  rollout::test::TempDir dir;
  dir.Write("bad.json", R"({"scenario":"unicycle.circle_start",
      "vary":{"grid":[{"param":"t_f","values":[1,2,3,-1]}]}})");
  const std::string binary = std::string(ROLLOUT_BINARY_DIR) + "/server/rollout";
  const std::string cmd = binary + " study " + dir.file("bad.json") + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  CHECK(WEXITSTATUS(status) == 2);
  CHECK_THAT(out, Catch::Contains("/vary/grid/0/values/3"));
  CHECK_THAT(out, Catch::Contains("[0.001, 100] s"));
}
