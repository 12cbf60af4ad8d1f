// api::ParseJson: the depth limit, duplicate keys and syntax errors, each with its pointer.
#include <catch2/catch.hpp>

#include <string>

#include "rollout/api/json_parse.h"
#include "rollout/api/run_request.h"

namespace {

using rollout::api::Json;
using rollout::api::JsonParseError;
using rollout::api::ParseJson;

std::string NestedArrays(std::size_t depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}

}  // namespace

TEST_CASE("ParseJson reads ordinary documents like nlohmann's parser", "[api][json]") {
  const std::string text =
      R"({"scenario":"unicycle.straight","params":{"t_f":4,"x0":[1,-2,0.5]},"seed":18446744073709551615,)"
      R"("label":"caf\u00e9","mode":"live","ok":true,"none":null})";
  JsonParseError error;
  auto doc = ParseJson(text, error);
  REQUIRE(doc);
  CHECK(*doc == Json::parse(text));
  CHECK(doc->at("seed").is_number_unsigned());
  CHECK(doc->at("params").at("x0").at(1) == -2);
  CHECK(doc->at("label") == "caf\xc3\xa9");
}

TEST_CASE("ParseJson accepts 64 levels and refuses 65 with the pointer of the 65th", "[api][json]") {
  JsonParseError error;
  CHECK(ParseJson(NestedArrays(64), error));
  REQUIRE_FALSE(ParseJson(NestedArrays(65), error));
  CHECK(error.kind == JsonParseError::Kind::kTooDeep);
  std::string pointer;
  for (int i = 0; i < 64; ++i) pointer += "/0";
  CHECK(error.pointer == pointer);
  CHECK(error.message.find("64") != std::string::npos);

  REQUIRE_FALSE(ParseJson(R"({"a":{"b":[1,2,{"c":)" + NestedArrays(62) + "}]}}", error));
  CHECK(error.kind == JsonParseError::Kind::kTooDeep);
  CHECK(error.pointer.rfind("/a/b/2/c/0/0", 0) == 0);
}

TEST_CASE("ParseJson survives 200 000 levels (the stack-overflow body) and stops early",
          "[api][json]") {
  // Without the limit, building, copying or destroying this tree recursed 200 000 frames deep.
  const std::string body =
      R"({"scenario":"unicycle.straight","params":)" + NestedArrays(200'000) + "}";
  JsonParseError error;
  REQUIRE_FALSE(ParseJson(body, error));
  CHECK(error.kind == JsonParseError::Kind::kTooDeep);
  CHECK(error.pointer.rfind("/params/0/0/", 0) == 0);
  CHECK(error.pointer.size() == std::string("/params").size() + 2 * 63);  // depth 65
}

TEST_CASE("ParseJson refuses a duplicate key, naming it", "[api][json]") {
  JsonParseError error;
  REQUIRE_FALSE(ParseJson(R"({"scenario":"a","params":{"t_f":1,"t_f":9}})", error));
  CHECK(error.kind == JsonParseError::Kind::kDuplicateKey);
  CHECK(error.pointer == "/params/t_f");
  CHECK(error.message == "duplicate key 't_f'");

  REQUIRE_FALSE(ParseJson(R"({"a/b":1,"a/b":2})", error));
  CHECK(error.pointer == "/a~1b");
  REQUIRE_FALSE(ParseJson(R"([{"x":1},{"y":1,"y":1}])", error));
  CHECK(error.pointer == "/1/y");
  // The same key in two different objects is fine.
  CHECK(ParseJson(R"({"a":{"k":1},"b":{"k":2}})", error));
}

TEST_CASE("ParseJson reports syntax errors and overflowing numbers with the byte", "[api][json]") {
  JsonParseError error;
  REQUIRE_FALSE(ParseJson(R"({"scenario":)", error));
  CHECK(error.kind == JsonParseError::Kind::kSyntax);
  CHECK(error.byte == 13);
  CHECK(error.pointer.empty());
  REQUIRE_FALSE(ParseJson(R"({"speed":1e999})", error));
  CHECK(error.kind == JsonParseError::Kind::kSyntax);
  CHECK(error.message.find("1e999") != std::string::npos);
  REQUIRE_FALSE(ParseJson("{\"a\":1} x", error));
  REQUIRE_FALSE(ParseJson("", error));
  REQUIRE_FALSE(ParseJson("\"\xff\"", error));  // not UTF-8
}

TEST_CASE("CodePointCount counts code points, not bytes", "[api][json]") {
  using rollout::api::CodePointCount;
  CHECK(CodePointCount("") == 0);
  CHECK(CodePointCount("abc") == 3);
  CHECK(CodePointCount("caf\xc3\xa9") == 4);          // e acute: 2 bytes
  CHECK(CodePointCount("\xe2\x82\xac") == 1);         // euro sign: 3 bytes
  CHECK(CodePointCount("\xf0\x9f\x98\x80x") == 2);    // an emoji (4 bytes) and x
}
