// The Foxglove WebSocket protocol's pure parts (server/foxglove/foxglove_protocol.h): the binary
// Message Data layout of the specification (opcode 0x01, u32 LE, u64 LE, payload), client
// operations and their errors, rows bit for bit, SceneUpdate shapes, the embedded schema.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "rollout/api/codec.h"
#include "server/foxglove/foxglove_protocol.h"

using namespace rollout;
using namespace rollout::server::foxglove;
using Json = api::Json;

TEST_CASE("foxglove: Message Data is opcode 0x01, subscription id u32 LE, log time u64 LE, payload", "[foxglove]") {
  const std::string m = MessageData(0x01020304u, 0x1122334455667788ull, "{\"t\":0}");
  REQUIRE(m.size() == 1 + 4 + 8 + 7);
  const unsigned char expect[13] = {0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77,
                                    0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  CHECK(std::memcmp(m.data(), expect, 13) == 0);
  CHECK(m.substr(13) == "{\"t\":0}");
  CHECK(IsBinaryMessage(m));
  CHECK_FALSE(IsBinaryMessage(StatusMessage(StatusLevel::kError, "x")));
}

TEST_CASE("foxglove: subscribe and unsubscribe parse, bad ones name the pointer", "[foxglove]") {
  auto op = ParseClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":4294967295,"channelId":5}]})");
  auto* s = std::get_if<Subscribe>(&op);
  REQUIRE(s != nullptr);
  REQUIRE(s->subscriptions.size() == 2);
  CHECK(s->subscriptions[0] == std::make_pair(0u, 3u));
  CHECK(s->subscriptions[1] == std::make_pair(4294967295u, 5u));

  op = ParseClientMessage(R"({"op":"unsubscribe","subscriptionIds":[0,7]})");
  auto* u = std::get_if<Unsubscribe>(&op);
  REQUIRE(u != nullptr);
  CHECK(u->subscription_ids == std::vector<std::uint32_t>{0, 7});

  struct Bad {
    const char* text;
    const char* says;
  };
  for (const Bad& b : {Bad{"{", "malformed JSON"}, Bad{"[1]", "JSON object"},
                       Bad{R"({"subscriptions":[]})", "/op"},
                       Bad{R"({"op":"subscribe"})", "/subscriptions"},
                       Bad{R"({"op":"subscribe","subscriptions":[{"id":1}]})",
                           "/subscriptions/0/channelId"},
                       Bad{R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
                           "/subscriptions/0/id"},
                       Bad{R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
                           "/subscriptions/0/id"},
                       Bad{R"({"op":"unsubscribe","subscriptionIds":["a"]})", "/subscriptionIds/0"},
                       Bad{R"({"op":"advertise","channels":[]})", "unsupported operation 'advertise'"},
                       Bad{R"({"op":"subscribe","op":"unsubscribe"})", "duplicate key"}}) {
    INFO(b.text);
    op = ParseClientMessage(b.text);
    auto* e = std::get_if<ClientError>(&op);
    REQUIRE(e != nullptr);
    CHECK(e->message.find(b.says) != std::string::npos);
  }
}

TEST_CASE("foxglove: a row is a JSON object whose numbers read back bit for bit", "[foxglove]") {
  const std::vector<core::ChannelInfo> ch = {{"t", "s", "time"}, {"x", "m", "x"},
                                             {"a\"b", "1", "quoted"}, {"z", "1", "nan"}};
  RowEncoder enc(ch);
  const double row[4] = {0.1 + 0.2, -0.0, 5e-324, std::numeric_limits<double>::quiet_NaN()};
  const Json j = Json::parse(enc.Encode(row));
  CHECK(j.at("t").get<double>() == 0.1 + 0.2);
  CHECK(j.at("a\"b").get<double>() == 5e-324);
  CHECK(j.at("z").is_null());
  // -0 is written as "-0" (a JSON reader in a browser gives -0 back).
  CHECK(enc.Encode(row).find("\"x\":-0,") != std::string::npos);
}

TEST_CASE("foxglove: a SceneUpdate holds each shape in its primitive list, stamped with t", "[foxglove]") {
  std::vector<core::SceneEntity> es(1);
  es[0].id = "arm";
  core::SceneShape cube;
  cube.kind = core::ShapeKind::kCube;
  cube.position = {1, 2, 3};
  cube.orientation = core::YawQuat(M_PI / 2);
  cube.size = {0.5, 0.25, 0.125};
  core::SceneShape line;
  line.kind = core::ShapeKind::kLineStrip;
  line.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  line.thickness = 0.01;
  es[0].shapes = {cube, line};
  const Json u = Json::parse(SceneUpdateJson(es, 12.345678901));
  const Json& e = u.at("entities").at(0);
  CHECK(e.at("id") == "arm");
  CHECK(e.at("frame_id") == "world");
  CHECK(e.at("timestamp").at("sec") == 12);
  CHECK(e.at("timestamp").at("nsec") == 345678901);
  CHECK(e.at("cubes").size() == 1);
  CHECK(e.at("cubes")[0].at("pose").at("position").at("y") == 2.0);
  CHECK(std::abs(e.at("cubes")[0].at("pose").at("orientation").at("w").get<double>() -
                 std::sqrt(0.5)) < 1e-15);
  CHECK(e.at("lines").size() == 1);
  CHECK(e.at("lines")[0].at("type") == 0);  // LINE_STRIP
  CHECK(e.at("lines")[0].at("points").size() == 3);
  CHECK(e.at("spheres").empty());
  CHECK(u.at("deletions").empty());
}

TEST_CASE("foxglove: the embedded SceneUpdate schema is Foxglove's foxglove.SceneUpdate", "[foxglove]") {
  const Json schema = Json::parse(SceneUpdateSchema());
  CHECK(schema.at("title") == "foxglove.SceneUpdate");
  const Json& entity = schema.at("properties").at("entities").at("items").at("properties");
  for (const char* k : {"timestamp", "frame_id", "id", "lifetime", "cubes", "spheres", "cylinders",
                        "lines"}) {
    INFO(k);
    CHECK(entity.contains(k));
  }
  CHECK(SceneUpdateSchema().find('\n') == std::string::npos);  // compacted
}

TEST_CASE("foxglove: serverInfo offers no capability and advertise lists its channels", "[foxglove]") {
  const Json info = Json::parse(ServerInfoMessage("rollout", "42"));
  CHECK(info.at("op") == "serverInfo");
  CHECK(info.at("capabilities").empty());
  CHECK(info.at("sessionId") == "42");
  ChannelAd c;
  c.id = 7;
  c.topic = "/rollout/r_1/unicycle.straight";
  c.schema_name = "rollout.unicycle.straight";
  c.schema = "{}";
  const Json ad = Json::parse(AdvertiseMessage({c}));
  CHECK(ad.at("channels").at(0).at("id") == 7);
  CHECK(ad.at("channels").at(0).at("encoding") == "json");
  CHECK(ad.at("channels").at(0).at("schemaEncoding") == "jsonschema");
  CHECK(Json::parse(UnadvertiseMessage({7, 8})).at("channelIds") == Json::array({7, 8}));
  CHECK(Json::parse(StatusMessage(StatusLevel::kError, "bad")).at("level") == 2);
}
