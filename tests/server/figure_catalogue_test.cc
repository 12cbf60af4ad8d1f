// The gallery's catalogue (server/handlers/figure_catalogue.h): what start-up refuses, and
// GET /api/figures[/{id}] serving the document as it is, on a real server on 127.0.0.1.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "http_client.h"
#include "rollout_build_paths.h"
#include "server/handlers/figure_catalogue.h"
#include "test_server.h"

using namespace rollout::testing;
using rollout::server::handlers::ParseFigureCatalogue;

namespace {

const char* kCatalogueRun = R"({"scenario": "unicycle.straight", "params": {"t_f": 2}})";
const char* kCatalogueStudy =
    R"({"scenario": "unicycle.circle_start", "vary": {"grid": [{"param": "t_f", "values": [1, 2, 3]}]}})";

std::string FigureEntryText(const std::string& id, const std::string& request) {
  return R"({"id": ")" + id + R"(", "paper": "tbg", "figures": "Fig. 1", "title": "t",
             "caption": "c", "claim": "k", "plots": [{"x": "t", "y": ["v"]}],
             "checks": [{"text": "x", "of": "status", "eq": "succeeded"}], )" +
         request + "}";
}

std::string CatalogueText(const std::string& entries) { return R"({"figures": [)" + entries + "]}"; }

// The error of a catalogue start-up must refuse ("" when it is accepted).
std::string CatalogueRefusal(const std::string& text) {
  std::string error;
  const auto catalogue = ParseFigureCatalogue(text, error);
  if (catalogue) return "";
  return error.empty() ? "(refused without a reason)" : error;
}

std::string ReadCatalogueFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("figure catalogue: a run entry and a study entry are accepted and kept as written",
          "[figures]") {
  const std::string text = CatalogueText(FigureEntryText("a.run", std::string(R"("run": )") + kCatalogueRun) + ", " +
                                     FigureEntryText("b.study", std::string(R"("study": )") + kCatalogueStudy));
  std::string error;
  const auto catalogue = ParseFigureCatalogue(text, error);
  REQUIRE(catalogue);
  CHECK(error.empty());
  REQUIRE(catalogue->entries.size() == 2);
  const auto list = nlohmann::json::parse(catalogue->list_json);
  CHECK(list == nlohmann::json::parse(text));
  CHECK(nlohmann::json::parse(catalogue->entries.at("b.study")) == list.at("figures").at(1));
}

TEST_CASE("figure catalogue: start-up names the entry, the field and the reason it refuses",
          "[figures]") {
  const std::string run = std::string(R"("run": )") + kCatalogueRun;
  CHECK(CatalogueRefusal("{\"figures\": [") .find("not valid JSON") == 0);
  CHECK(CatalogueRefusal(R"({"figure": []})") == "/figures: must be an array");
  CHECK(CatalogueRefusal(CatalogueText(FigureEntryText("a", run) + ", " + FigureEntryText("a", run))) ==
        "/figures/1/id: 'a' is used twice");
  CHECK(CatalogueRefusal(CatalogueText(FigureEntryText("Fig 4", run))).find("/figures/0/id: must be") == 0);
  CHECK(CatalogueRefusal(CatalogueText(FigureEntryText("a", run + R"(, "study": )" + kCatalogueStudy))) ==
        "/figures/0: needs exactly one of \"run\" and \"study\"");
  CHECK(CatalogueRefusal(CatalogueText(FigureEntryText("a", R"("note": "no request")"))) ==
        "/figures/0: needs exactly one of \"run\" and \"study\"");
  // The request is checked by the parser POST /api/runs uses: a bound, with the pointer.
  const std::string bad_run = CatalogueRefusal(
      CatalogueText(FigureEntryText("a", R"("run": {"scenario": "unicycle.straight", "params": {"t_f": -1}})")));
  CHECK(bad_run.find("/figures/0/run/params/t_f: ") == 0);
  const std::string bad_study = CatalogueRefusal(CatalogueText(FigureEntryText(
      "a", R"("study": {"scenario": "unicycle.straight", "vary": {"grid": [{"param": "no_such", "values": [1]}]}})")));
  CHECK(bad_study.find("/figures/0/study/vary/grid/0/param: ") == 0);
  CHECK(CatalogueRefusal(CatalogueText(R"({"id": "a", "run": {"scenario": "unicycle.straight"}})")) ==
        "/figures/0/paper: must be a string");
}

TEST_CASE("GET /api/figures serves the repository catalogue, one entry by id, 404 otherwise",
          "[figures][http]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const auto file = nlohmann::json::parse(ReadCatalogueFile(std::string(ROLLOUT_API_DIR) + "/figures.json"));
  REQUIRE(file.at("figures").size() > 0);

  const auto list = client.Get("/api/figures");
  REQUIRE(list.status == 200);
  CHECK(list.header("content-type") == "application/json");
  CHECK(list.json() == file);

  const auto& first = file.at("figures").at(0);
  const auto one = client.Get("/api/figures/" + first.at("id").get<std::string>());
  REQUIRE(one.status == 200);
  CHECK(one.json() == first);

  const auto missing = client.Get("/api/figures/no.such");
  CHECK(missing.status == 404);
  CHECK(missing.header("content-type") == "application/problem+json");
}

TEST_CASE("a server whose catalogue is wrong refuses to start, a missing one serves 404",
          "[figures][http]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.figures = (dir.path() / "figures.json").string();
  {
    std::ofstream out(config.figures);
    out << CatalogueText(FigureEntryText("a", R"("run": {"scenario": "no.such"})"));
  }
  auto refused = rollout::server::app::Server::Start(config);
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find(config.figures + ": /figures/0/run/scenario: ") !=
        std::string::npos);

  config.figures = (dir.path() / "absent.json").string();
  TestServer server(config);
  HttpClient client(server.port());
  CHECK(client.Get("/api/figures").status == 404);
  CHECK(client.Get("/api/health").status == 200);
}
