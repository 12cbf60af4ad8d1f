// libFuzzer target: a request target as the HTTP layer receives it ("/api/runs/ID/samples?...",
// "/api/runs?..."), through the parsers of the two query-taking endpoints and, when a query is
// accepted, the real store read and both samples formats. The literal "RUNID" in the input is
// replaced by the id of the fixture's finished run, so the fuzzer reaches the sample reads
// without guessing a random id.
#include <cstddef>
#include <cstdint>
#include <string>

#include "check.h"
#include "fixture.h"
#include "server/handlers/run_requests.h"
#include "server/handlers/samples_format.h"
#include "server/net/target.h"

namespace {

rollout::fuzz::ServiceFixture& Fixture() {
  static auto* fixture = new rollout::fuzz::ServiceFixture();  // lives until exit
  return *fixture;
}

std::string WithRunId(std::string text, const std::string& id) {
  for (std::size_t at = text.find("RUNID"); at != std::string::npos; at = text.find("RUNID", at)) {
    text.replace(at, 5, id);
    at += id.size();
  }
  return text;
}

}  // namespace

// The fixture (a finished run, for the ws target a live one) is made before the first input, so
// its set-up time does not count against libFuzzer's per-input timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)Fixture();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rollout;
  auto& fx = Fixture();
  const std::string input =
      WithRunId(std::string(reinterpret_cast<const char*>(data), size), fx.finished_id());
  std::string error;
  const auto target = server::net::ParseTarget(input, &error);
  if (!target) {
    FUZZ_CHECK(!error.empty(), "a refused target without a reason");
    return 0;
  }

  auto filter = server::handlers::ParseRunFilter(target->query);
  if (!filter.ok()) {
    fuzz::CheckClientError(filter.error());
  } else {
    auto page = fx.service().List(*filter);
    if (page.ok()) {
      FUZZ_CHECK(page->runs.size() <= 500, "a page larger than the limit bound");
    } else {
      fuzz::CheckClientError(page.error());
    }
  }

  auto query = server::handlers::ParseSamplesQuery(target->query);
  if (!query.ok()) {
    fuzz::CheckClientError(query.error());
    return 0;
  }
  FUZZ_CHECK(query->every >= 1, "every < 1 accepted");
  auto table = fx.service().Samples(fx.finished_id(), *query);
  if (!table.ok()) {
    fuzz::CheckClientError(table.error());
    return 0;
  }
  FUZZ_CHECK(!table->channels.empty() && table->channels.front().name == "t",
             "the first column is not t");
  FUZZ_CHECK(table->rows.width == static_cast<int>(table->channels.size()),
             "row width differs from the channel count");
  FUZZ_CHECK(table->rows.values.size() ==
                 table->rows.indices.size() * static_cast<std::size_t>(table->rows.width),
             "values are not rows x width");
  for (std::size_t i = 1; i < table->rows.indices.size(); ++i) {
    FUZZ_CHECK(table->rows.indices[i] > table->rows.indices[i - 1], "indices not increasing");
  }
  const std::string json = server::handlers::SamplesToJson(*table, query->every);
  FUZZ_CHECK(api::Json::accept(json), "the samples JSON does not parse");
  const std::string csv = server::handlers::SamplesToCsv(*table);
  FUZZ_CHECK(!csv.empty() && csv.back() == '\n', "the CSV does not end with a line");
  return 0;
}
