#pragma once
// The Foxglove WebSocket protocol v1 (subprotocol `foxglove.websocket.v1`, the public
// specification of foxglove/ws-protocol, docs/spec.md), the parts this server speaks: pure
// functions from values to the protocol's messages and from client text to operations, tested
// without a socket.
//
// Server -> client, JSON text:
//   {"op":"serverInfo","name":..,"capabilities":[],"metadata":{..},"sessionId":..}
//   {"op":"advertise","channels":[{id,topic,encoding,schemaName,schema,schemaEncoding}]}
//   {"op":"unadvertise","channelIds":[..]}
//   {"op":"status","level":0|1|2,"message":..}                      (2: error)
// Server -> client, binary: Message Data = 0x01, u32 LE subscription id, u64 LE log time [ns],
//   the payload (here a JSON document).
// Client -> server, JSON text: {"op":"subscribe","subscriptions":[{"id":u32,"channelId":u32}]},
//   {"op":"unsubscribe","subscriptionIds":[u32]}. No capability is advertised, so every other
//   operation (and every binary client message) is answered by an error status.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "rollout/core/channels.h"
#include "rollout/core/scene.h"

namespace rollout::server::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

struct ChannelAd {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding = "json";
  std::string schema_name;
  std::string schema;  // JSON Schema text
  std::string schema_encoding = "jsonschema";
};

std::string ServerInfoMessage(const std::string& name, const std::string& session_id);
std::string AdvertiseMessage(const std::vector<ChannelAd>& channels);
std::string UnadvertiseMessage(const std::vector<std::uint32_t>& channel_ids);
std::string StatusMessage(StatusLevel level, const std::string& message);

// True for the binary messages this module builds (Message Data), false for JSON text: a JSON
// message starts with '{', Message Data with its opcode 0x01.
bool IsBinaryMessage(std::string_view message);
// 0x01, subscription_id (u32 LE), log_time_ns (u64 LE), payload.
std::string MessageData(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                        std::string_view payload);

// One client operation, parsed. An error names the JSON pointer of the offending part.
struct Subscribe {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscriptions;  // (id, channelId)
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
struct ClientError {
  std::string message;  // e.g. "/subscriptions/0/channelId: must be an integer in [0, 2^32)"
};
using ClientOp = std::variant<Subscribe, Unsubscribe, ClientError>;
ClientOp ParseClientMessage(std::string_view text);

// A run's samples as one JSON object per row, {"t":..,"x":..}, keys in channel order, numbers in
// shortest round-trip form (a client's double equals the stored one bit for bit), non-finite as
// null. Keys are escaped once.
class RowEncoder {
 public:
  explicit RowEncoder(const std::vector<core::ChannelInfo>& channels);
  std::string Encode(const double* row) const;
  std::size_t width() const { return keys_.size(); }

 private:
  std::vector<std::string> keys_;  // "\"name\":"
};

// `entities` at simulated time t [s] as a foxglove.SceneUpdate JSON message: every entity with
// frame_id "world", timestamp {sec, nsec} = t, lifetime 0 (until replaced: the next update with
// the same ids replaces it), frame_locked false, its shapes as cubes, spheres, cylinders or
// lines (LINE_STRIP), and the other primitive arrays empty.
std::string SceneUpdateJson(const std::vector<core::SceneEntity>& entities, double t);
// Foxglove's published JSON Schema of foxglove.SceneUpdate (scene_update.schema.json), compact.
const std::string& SceneUpdateSchema();

}  // namespace rollout::server::foxglove
