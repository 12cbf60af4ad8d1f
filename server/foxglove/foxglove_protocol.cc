#include "server/foxglove/foxglove_protocol.h"

#include <cmath>
#include <limits>

#include "rollout/api/codec.h"
#include "rollout/api/json_parse.h"

namespace rollout::server::foxglove {

extern const char* const kSceneUpdateSchemaText;  // generated: scene_update_schema.cc.in

namespace {

using Json = api::Json;
using OrderedJson = nlohmann::ordered_json;

std::string Dump(const OrderedJson& j) {
  return j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
}

void PutU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutU64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// A JSON number that is an integer in [0, 2^32): the protocol's ids.
bool AsU32(const Json& j, std::uint32_t& out) {
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!(v >= 0.0 && v <= 4294967295.0) || std::floor(v) != v) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  return false;
}

OrderedJson Vec3(const core::SceneVec3& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
OrderedJson Pose(const core::SceneShape& s) {
  return {{"position", Vec3(s.position)},
          {"orientation",
           {{"x", s.orientation.x}, {"y", s.orientation.y}, {"z", s.orientation.z},
            {"w", s.orientation.w}}}};
}
OrderedJson Color(const core::SceneColor& c) {
  return {{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}};
}

}  // namespace

std::string ServerInfoMessage(const std::string& name, const std::string& session_id) {
  return Dump({{"op", "serverInfo"},
               {"name", name},
               {"capabilities", OrderedJson::array()},
               {"metadata", {{"topics", "/rollout/{run}/{scenario}: samples; .../scene: "
                                        "foxglove.SceneUpdate"}}},
               {"sessionId", session_id}});
}

std::string AdvertiseMessage(const std::vector<ChannelAd>& channels) {
  OrderedJson list = OrderedJson::array();
  for (const ChannelAd& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return Dump({{"op", "advertise"}, {"channels", list}});
}

std::string UnadvertiseMessage(const std::vector<std::uint32_t>& channel_ids) {
  return Dump({{"op", "unadvertise"}, {"channelIds", channel_ids}});
}

std::string StatusMessage(StatusLevel level, const std::string& message) {
  return Dump({{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

bool IsBinaryMessage(std::string_view message) {
  return !message.empty() && static_cast<std::uint8_t>(message.front()) == kMessageDataOpcode;
}

std::string MessageData(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                        std::string_view payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(static_cast<char>(kMessageDataOpcode));
  PutU32(out, subscription_id);
  PutU64(out, log_time_ns);
  out.append(payload);
  return out;
}

ClientOp ParseClientMessage(std::string_view text) {
  api::JsonParseError error;
  std::optional<Json> doc = api::ParseJson(text, error);
  if (!doc) {
    return ClientError{"malformed JSON" + (error.pointer.empty() ? "" : " at " + error.pointer) +
                       ": " + error.message};
  }
  if (!doc->is_object()) return ClientError{"a client message must be a JSON object with \"op\""};
  auto op = doc->find("op");
  if (op == doc->end() || !op->is_string()) {
    return ClientError{"/op: missing, or not a string"};
  }
  const std::string name = op->get<std::string>();
  if (name == "subscribe") {
    auto list = doc->find("subscriptions");
    if (list == doc->end() || !list->is_array()) {
      return ClientError{"/subscriptions: must be an array of {id, channelId}"};
    }
    Subscribe s;
    for (size_t i = 0; i < list->size(); ++i) {
      const Json& item = (*list)[i];
      const std::string at = "/subscriptions/" + std::to_string(i);
      if (!item.is_object()) return ClientError{at + ": must be an object {id, channelId}"};
      std::uint32_t id = 0, channel = 0;
      auto id_it = item.find("id");
      if (id_it == item.end() || !AsU32(*id_it, id)) {
        return ClientError{at + "/id: must be an integer in [0, 2^32)"};
      }
      auto ch_it = item.find("channelId");
      if (ch_it == item.end() || !AsU32(*ch_it, channel)) {
        return ClientError{at + "/channelId: must be an integer in [0, 2^32)"};
      }
      s.subscriptions.emplace_back(id, channel);
    }
    return s;
  }
  if (name == "unsubscribe") {
    auto list = doc->find("subscriptionIds");
    if (list == doc->end() || !list->is_array()) {
      return ClientError{"/subscriptionIds: must be an array of subscription ids"};
    }
    Unsubscribe u;
    for (size_t i = 0; i < list->size(); ++i) {
      std::uint32_t id = 0;
      if (!AsU32((*list)[i], id)) {
        return ClientError{"/subscriptionIds/" + std::to_string(i) +
                           ": must be an integer in [0, 2^32)"};
      }
      u.subscription_ids.push_back(id);
    }
    return u;
  }
  return ClientError{"/op: unsupported operation '" + name +
                     "' (this server has no capabilities: only subscribe and unsubscribe)"};
}

RowEncoder::RowEncoder(const std::vector<core::ChannelInfo>& channels) {
  for (const auto& c : channels) {
    keys_.push_back(Json(c.name).dump(-1, ' ', false, Json::error_handler_t::replace) + ":");
  }
}

std::string RowEncoder::Encode(const double* row) const {
  std::string out;
  out.reserve(2 + keys_.size() * 32);
  out += '{';
  for (size_t c = 0; c < keys_.size(); ++c) {
    if (c) out += ',';
    out += keys_[c];
    api::AppendJsonNumber(out, row[c]);
  }
  out += '}';
  return out;
}

std::string SceneUpdateJson(const std::vector<core::SceneEntity>& entities, double t) {
  // time {sec, nsec}: nsec in [0, 1e9), from the same rounding as the log time.
  const double ns = std::isfinite(t) && t > 0.0 ? std::round(t * 1e9) : 0.0;
  const auto total = static_cast<std::uint64_t>(ns);
  const OrderedJson stamp = {{"sec", total / 1'000'000'000u}, {"nsec", total % 1'000'000'000u}};
  OrderedJson list = OrderedJson::array();
  for (const core::SceneEntity& e : entities) {
    OrderedJson cubes = OrderedJson::array(), spheres = OrderedJson::array(),
                cylinders = OrderedJson::array(), lines = OrderedJson::array();
    for (const core::SceneShape& s : e.shapes) {
      switch (s.kind) {
        case core::ShapeKind::kCube:
          cubes.push_back({{"pose", Pose(s)}, {"size", Vec3(s.size)}, {"color", Color(s.color)}});
          break;
        case core::ShapeKind::kSphere:
          spheres.push_back(
              {{"pose", Pose(s)}, {"size", Vec3(s.size)}, {"color", Color(s.color)}});
          break;
        case core::ShapeKind::kCylinder:
          cylinders.push_back({{"pose", Pose(s)},
                               {"size", Vec3(s.size)},
                               {"bottom_scale", 1.0},
                               {"top_scale", 1.0},
                               {"color", Color(s.color)}});
          break;
        case core::ShapeKind::kLineStrip: {
          OrderedJson points = OrderedJson::array();
          for (const auto& p : s.points) points.push_back(Vec3(p));
          core::SceneShape identity;
          lines.push_back({{"type", 0},  // LINE_STRIP
                           {"pose", Pose(identity)},
                           {"thickness", s.thickness},
                           {"scale_invariant", false},
                           {"points", points},
                           {"color", Color(s.color)},
                           {"colors", OrderedJson::array()},
                           {"indices", OrderedJson::array()}});
          break;
        }
      }
    }
    list.push_back({{"timestamp", stamp},
                    {"frame_id", "world"},
                    {"id", e.id},
                    {"lifetime", {{"sec", 0}, {"nsec", 0}}},
                    {"frame_locked", false},
                    {"metadata", OrderedJson::array()},
                    {"arrows", OrderedJson::array()},
                    {"cubes", cubes},
                    {"spheres", spheres},
                    {"cylinders", cylinders},
                    {"lines", lines},
                    {"triangles", OrderedJson::array()},
                    {"texts", OrderedJson::array()},
                    {"models", OrderedJson::array()}});
  }
  return Dump({{"deletions", OrderedJson::array()}, {"entities", list}});
}

const std::string& SceneUpdateSchema() {
  // Compacted once: the advertisement carries the schema text, 50 KB pretty-printed.
  static const std::string compact =
      OrderedJson::parse(kSceneUpdateSchemaText)
          .dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
  return compact;
}

}  // namespace rollout::server::foxglove
