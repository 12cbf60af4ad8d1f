// The JSON/CSV codec: pointers, parameter parsing, round trips.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>

#include "rollout/api/codec.h"

using namespace rollout;

namespace {
core::ScenarioInfo Info() {
  core::ScenarioInfo info;
  info.id = "test.codec";
  info.params = {core::PositiveNumber("rho_n", "m", 0.05, 1.0, "radius"),
                 core::Integer("seed", 0, 0, 1e9, "seed"),
                 core::Choice("gamma_mode", "exact", {"exact", "paper"}, "mode"),
                 core::Vector("l", "m", {1, 1}, 0.0, 5.0, 2, 4, "links")};
  return info;
}
}  // namespace

TEST_CASE("JSON pointers escape ~ and / and keep vector indices", "[codec]") {
  CHECK(api::PointerToken("a/b~c") == "a~1b~0c");
  CHECK(api::ParamPointer("rho_n") == "/params/rho_n");
  CHECK(api::ParamPointer("l/3") == "/params/l/3");
}

TEST_CASE("ParamsFromJson checks JSON types and ranges with one pointer per field", "[codec]") {
  std::vector<api::FieldError> errors;
  auto ok = api::ParamsFromJson(api::Json::parse(R"({"rho_n":0.1,"gamma_mode":"paper","l":[1,2,3]})"),
                                Info(), errors);
  REQUIRE(errors.empty());
  CHECK(std::get<double>(ok.at("rho_n")) == 0.1);
  CHECK(std::get<std::vector<double>>(ok.at("l")).size() == 3);

  errors.clear();
  auto bad = api::ParamsFromJson(
      api::Json::parse(R"({"rho_n":"x","seed":1.5,"gamma_mode":3,"l":[1,"a"],"zz":1})"), Info(), errors);
  CHECK(bad.empty());
  std::set<std::string> pointers;
  for (const auto& e : errors) pointers.insert(e.pointer);
  CHECK(pointers == std::set<std::string>{"/params/rho_n", "/params/seed", "/params/gamma_mode",
                                          "/params/l/1", "/params/zz"});

  errors.clear();
  api::ParamsFromJson(api::Json::parse(R"({"rho_n":-1,"l":[1,9]})"), Info(), errors);
  REQUIRE(errors.size() == 2);
  pointers.clear();
  for (const auto& e : errors) pointers.insert(e.pointer);
  CHECK(pointers == std::set<std::string>{"/params/rho_n", "/params/l/1"});

  errors.clear();
  api::ParamsFromJson(api::Json::parse("[1]"), Info(), errors);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].pointer == "/params");
}

TEST_CASE("command-line values parse by type", "[codec]") {
  const auto info = Info();
  auto v = api::ParamFromText(*info.FindParam("l"), "[1, 2.5,3]");
  REQUIRE(v.ok());
  CHECK(std::get<std::vector<double>>(*v) == std::vector<double>{1, 2.5, 3});
  CHECK_FALSE(api::ParamFromText(*info.FindParam("rho_n"), "0.05m").ok());
  CHECK(std::get<double>(*api::ParamFromText(*info.FindParam("rho_n"), "5e-2")) == 0.05);
}

TEST_CASE("CSV rows round-trip doubles exactly", "[codec]") {
  const double row[] = {0.1, 1.0 / 3.0, -2.5e-300, 12345678.123456789};
  std::ostringstream out;
  api::WriteCsvHeader(out, {{"t", "s", ""}, {"a", "m", ""}, {"b", "m", ""}, {"c", "m", ""}});
  api::WriteCsvRow(out, row, 4);
  std::istringstream in(out.str());
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  CHECK(header == "t,a,b,c");
  std::istringstream cells(line);
  std::string cell;
  for (double expected : row) {
    std::getline(cells, cell, ',');
    CHECK(std::strtod(cell.c_str(), nullptr) == expected);
  }
}

TEST_CASE("summaries encode non-finite values as null", "[codec]") {
  const auto j = api::ToJson(core::Summary{{"a", 1.5}, {"b", std::nan("")}});
  CHECK(j["a"] == 1.5);
  CHECK(j["b"].is_null());
}

TEST_CASE("a JSON number is the shortest round-trip text, null when not finite", "[codec]") {
  std::string out;
  for (const double v : {0.1, -0.0, 1e-320, 123456789.125, -2.5e300}) {
    out.clear();
    api::AppendJsonNumber(out, v);
    // strtod: nlohmann reads "-0" as the integer 0 and would lose the sign.
    const double back = std::strtod(out.c_str(), nullptr);
    INFO(out);
    CHECK(std::memcmp(&back, &v, sizeof v) == 0);  // bit for bit, -0.0 and the denormal too
  }
  out = "[";
  api::AppendJsonNumber(out, std::nan(""));
  out += ",";
  api::AppendJsonNumber(out, -INFINITY);
  out += ",";
  api::AppendJsonNumber(out, 0.1);
  out += "]";
  CHECK(out == "[null,null,0.1]");
}
