// The golden messages in api/examples/ (named <Schema>.<variant>.json) parse, and each conforms
// to its schema in api/openapi.json; the request examples are accepted by ParseRunRequest. So
// the document, the examples and the parser stay in step.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>

#include "rollout/api/run_request.h"
#include "rollout/api/study_spec.h"
#include "rollout_build_paths.h"

namespace {

using rollout::api::Json;
namespace fs = std::filesystem;

Json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return Json::parse(s.str());
}

// The subset of JSON Schema 2020-12 the document uses: $ref, type, const, enum, required,
// properties, additionalProperties:false, items, allOf, oneOf, minimum, maximum,
// exclusiveMinimum, maxLength. Appends "where: why" lines to `problems`.
class SchemaCheck {
 public:
  explicit SchemaCheck(const Json& doc) : doc_(doc) {}

  void Check(const Json& schema, const Json& value, const std::string& where,
             std::vector<std::string>& problems) const {
    if (auto r = schema.find("$ref"); r != schema.end()) {
      const std::string ref = r->get<std::string>();
      REQUIRE(ref.rfind("#/", 0) == 0);
      Check(doc_.at(Json::json_pointer(ref.substr(1))), value, where, problems);
      return;
    }
    if (auto t = schema.find("type"); t != schema.end()) {
      bool any = false;
      for (const auto& name : t->is_array() ? *t : Json::array({*t})) {
        any = any || IsType(value, name.get<std::string>());
      }
      if (!any) problems.push_back(where + ": not of type " + t->dump());
    }
    if (auto c = schema.find("const"); c != schema.end() && value != *c) {
      problems.push_back(where + ": must be " + c->dump());
    }
    if (auto e = schema.find("enum"); e != schema.end()) {
      if (std::find(e->begin(), e->end(), value) == e->end()) {
        problems.push_back(where + ": not one of " + e->dump());
      }
    }
    if (value.is_number()) {
      const double v = value.get<double>();
      if (auto m = schema.find("minimum"); m != schema.end() && v < m->get<double>())
        problems.push_back(where + ": below minimum");
      if (auto m = schema.find("maximum"); m != schema.end() && v > m->get<double>())
        problems.push_back(where + ": above maximum");
      if (auto m = schema.find("exclusiveMinimum"); m != schema.end() && v <= m->get<double>())
        problems.push_back(where + ": not above exclusiveMinimum");
    }
    if (value.is_string()) {
      if (auto m = schema.find("maxLength");
          m != schema.end() && value.get_ref<const std::string&>().size() > m->get<size_t>())
        problems.push_back(where + ": too long");
    }
    if (value.is_object()) {
      if (auto req = schema.find("required"); req != schema.end()) {
        for (const auto& key : *req) {
          if (!value.contains(key.get<std::string>()))
            problems.push_back(where + ": missing " + key.get<std::string>());
        }
      }
      const auto props = schema.find("properties");
      for (const auto& [key, v] : value.items()) {
        if (props != schema.end() && props->contains(key)) {
          Check(props->at(key), v, where + "/" + key, problems);
        } else if (schema.value("additionalProperties", Json(true)) == Json(false)) {
          problems.push_back(where + ": unexpected property " + key);
        }
      }
    }
    if (value.is_array()) {
      if (auto items = schema.find("items"); items != schema.end()) {
        for (size_t i = 0; i < value.size(); ++i) {
          Check(*items, value[i], where + "/" + std::to_string(i), problems);
        }
      }
    }
    if (auto all = schema.find("allOf"); all != schema.end()) {
      for (const auto& s : *all) Check(s, value, where, problems);
    }
    if (auto one = schema.find("oneOf"); one != schema.end()) {
      int matches = 0;
      for (const auto& s : *one) {
        std::vector<std::string> sub;
        Check(s, value, where, sub);
        matches += sub.empty() ? 1 : 0;
      }
      if (matches != 1) problems.push_back(where + ": matches " + std::to_string(matches) + " of oneOf");
    }
  }

 private:
  static bool IsType(const Json& v, const std::string& t) {
    if (t == "object") return v.is_object();
    if (t == "array") return v.is_array();
    if (t == "string") return v.is_string();
    if (t == "number") return v.is_number();
    if (t == "integer") return v.is_number_integer() ||
                               (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()));
    if (t == "boolean") return v.is_boolean();
    if (t == "null") return v.is_null();
    return false;
  }
  const Json& doc_;
};

const fs::path kApiDir = ROLLOUT_API_DIR;

}  // namespace

TEST_CASE("the OpenAPI document is 3.1 and names every endpoint", "[api][openapi]") {
  const Json doc = ReadJson(kApiDir / "openapi.json");
  CHECK(doc.at("openapi").get<std::string>().rfind("3.1", 0) == 0);
  for (const char* path : {"/api/health", "/api/openapi.json", "/api/scenarios",
                           "/api/scenarios/{id}", "/api/runs", "/api/runs/{id}",
                           "/api/runs/{id}/samples", "/api/runs/{id}/events",
                           "/api/runs/{id}/cancel", "/api/runs/{id}/stream", "/api/stream",
                           "/api/studies", "/api/studies/{id}", "/api/studies/{id}/members",
                           "/api/studies/{id}/cancel", "/api/studies/{id}/stream",
                           "/api/figures", "/api/figures/{id}"}) {
    INFO(path);
    CHECK(doc.at("paths").contains(path));
  }
  // Every $ref resolves.
  std::vector<std::string> dangling;
  std::function<void(const Json&)> walk = [&](const Json& j) {
    if (j.is_object()) {
      if (auto r = j.find("$ref"); r != j.end()) {
        const std::string ref = r->get<std::string>();
        if (!doc.contains(Json::json_pointer(ref.substr(1)))) dangling.push_back(ref);
      }
      for (const auto& [k, v] : j.items()) walk(v);
    } else if (j.is_array()) {
      for (const auto& v : j) walk(v);
    }
  };
  walk(doc);
  CHECK(dangling.empty());
}

TEST_CASE("every golden example parses and matches its schema", "[api][examples]") {
  const Json doc = ReadJson(kApiDir / "openapi.json");
  const SchemaCheck check(doc);
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kApiDir / "examples")) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().filename().string();
    INFO(name);
    const std::string schema_name = name.substr(0, name.find('.'));
    REQUIRE(doc.at("components").at("schemas").contains(schema_name));
    const Json value = ReadJson(entry.path());
    std::vector<std::string> problems;
    check.Check(doc["components"]["schemas"][schema_name], value, "", problems);
    for (const auto& p : problems) INFO(p);
    CHECK(problems.empty());
    if (schema_name == "RunRequest") {
      std::vector<rollout::api::FieldError> errors;
      CHECK(rollout::api::ParseRunRequest(value, errors));
      for (const auto& e : errors) INFO(e.pointer << ": " << e.message);
      CHECK(errors.empty());
    }
    if (schema_name == "StudyRequest") {
      std::vector<rollout::api::FieldError> errors;
      CHECK(rollout::api::ParseStudySpec(value, errors));
      for (const auto& e : errors) INFO(e.pointer << ": " << e.message);
      CHECK(errors.empty());
    }
    ++count;
  }
  CHECK(count >= 15);
}

// The gallery's catalogue is a document of the API too: it conforms to its schema, and every
// entry's request is one the parsers of POST /api/runs and /api/studies accept.
TEST_CASE("the figure catalogue matches its schema and its requests parse", "[api][figures]") {
  const Json doc = ReadJson(kApiDir / "openapi.json");
  const SchemaCheck check(doc);
  const Json catalogue = ReadJson(kApiDir / "figures.json");
  std::vector<std::string> problems;
  check.Check(doc["components"]["schemas"]["FigureCatalogue"], catalogue, "", problems);
  std::string listed;
  for (const auto& p : problems) listed += p + "\n";
  INFO(listed);
  CHECK(problems.empty());
  REQUIRE(catalogue.at("figures").size() >= 18);
  for (const auto& entry : catalogue.at("figures")) {
    INFO(entry.at("id").get<std::string>());
    std::vector<rollout::api::FieldError> errors;
    if (entry.contains("run")) {
      CHECK(rollout::api::ParseRunRequest(entry.at("run"), errors));
    } else {
      CHECK(rollout::api::ParseStudySpec(entry.at("study"), errors));
    }
    std::string refused;
    for (const auto& e : errors) refused += e.pointer + ": " + e.message + "\n";
    INFO(refused);
    CHECK(errors.empty());
  }
}

TEST_CASE("the schema check itself rejects what it should", "[api][examples]") {
  const Json doc = ReadJson(kApiDir / "openapi.json");
  const SchemaCheck check(doc);
  const Json& schemas = doc["components"]["schemas"];
  std::vector<std::string> problems;
  check.Check(schemas["RunRequest"], Json{{"speed", 2}}, "", problems);  // no scenario
  CHECK(problems.size() == 1);
  problems.clear();
  check.Check(schemas["RunRequest"], Json{{"scenario", "x"}, {"colour", 1}}, "", problems);
  CHECK(problems.size() == 1);
  problems.clear();
  check.Check(schemas["WsFrames"], Json{{"type", "meta"}, {"first_index", 0}, {"rows", {{1, 2}}}},
              "", problems);
  CHECK(problems.size() == 1);
}
