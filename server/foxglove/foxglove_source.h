#pragma once
// WS /foxglove: one Foxglove WebSocket protocol v1 connection (foxglove_protocol.h) over the
// run service. It sends serverInfo, then advertises two channels per running run and
// unadvertises them when the run has ended:
//   /rollout/{run}/{scenario}        schema rollout.{scenario} (jsonschema of the channels, unit
//                                    in each description), one JSON object per sample row
//   /rollout/{run}/{scenario}/scene  foxglove.SceneUpdate from the system's core::SystemScene
//                                    (absent for a system without one)
// A subscription is a run Subscription of the stream hub (stream/subscription.h): rows in order
// from the first stored one, no gap, no duplicate, then `end`; each row becomes one Message Data
// with log time = round(t * 1e9) ns of simulated time.
//
// BOUNDS AND OVERFLOW POLICY (STYLE.md 10): this source holds at most one upstream message's
// rows converted (<= the hub's history_rows or one published batch), the control messages of
// one lifecycle message and the replies the session bounds; everything else waits in the hub's
// bounded per-subscriber queues. When one of them overflows (the client does not read fast
// enough), the client is DROPPED: its queues are discarded, it gets one status message with
// level error, and the connection is closed. Publishers never wait. At most
// kMaxSubscriptions subscriptions per connection (more: an error status, the rest kept).
//
// Threads: everything except the upstream subscriptions' notify callbacks runs on the
// connection's strand (the WebSocket session calls it serially).
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "server/foxglove/foxglove_protocol.h"
#include "server/jobs/run_service.h"
#include "server/net/ws_source.h"

namespace rollout::server::foxglove {

inline constexpr std::size_t kMaxSubscriptions = 64;

class FoxgloveSource final : public net::WsSource {
 public:
  // Subscribes to the lifecycle stream, then lists the running runs (so none is missed between
  // the two; a run seen twice is advertised once). kUnavailable when the hub's lifecycle
  // subscribers are at their bound.
  static ServiceResult<std::shared_ptr<FoxgloveSource>> Create(RunService& service,
                                                               std::string session_id);

  void SetNotify(std::function<void()> notify) override;
  std::shared_ptr<const std::string> TryPop() override;
  bool finished() override { return finished_ && control_.empty() && data_.empty(); }
  // Dropped, or about to be: an upstream queue overflowed (seen before TryPop processes it).
  bool dropped() override;
  std::optional<std::string> OnClientMessage(const std::string& text, bool authorized) override;
  std::optional<std::string> OnClientBinaryMessage(const std::string& data) override;
  std::string subprotocol() const override { return kSubprotocol; }
  bool IsBinary(const std::string& message) const override { return IsBinaryMessage(message); }
  void Close() override;

  FoxgloveSource(RunService& service, std::shared_ptr<Subscription> lifecycle,
                 std::string session_id);  // use Create

 private:
  struct RunEntry {
    std::string id;
    std::uint32_t samples_channel = 0;
    std::uint32_t scene_channel = 0;  // 0: none
    std::vector<core::ChannelInfo> channels;
    std::shared_ptr<const RowEncoder> encoder;
    std::shared_ptr<const core::SceneMapping> scene;
    bool ended = false;  // the lifecycle said it finished
    int open_subscriptions = 0;
  };
  struct ChannelRef {
    std::string run_id;
    bool scene = false;
  };
  struct Sub {
    std::uint32_t channel = 0;
    std::string run_id;
    bool scene = false;
    std::shared_ptr<Subscription> upstream;
    bool ended = false;
  };

  void OnRunJson(const api::Json& run);  // a run object (list or lifecycle)
  void Advertise(const api::Json& run);
  void MaybeUnadvertise(RunEntry& entry);
  // One upstream message of a subscription (it may end the subscription or drop the client).
  void OnRunMessage(std::uint32_t sub_id, Sub& sub, const std::string& message);
  // Its rows as Message Data (scene or samples) into data_.
  void OnFrames(std::uint32_t sub_id, const Sub& sub, const std::string& message);
  void EndSub(Sub& sub);
  void Drop(const std::string& reason);
  std::shared_ptr<const std::string> PopFront(std::deque<std::string>& q);

  RunService& service_;
  std::shared_ptr<Subscription> lifecycle_;
  std::function<void()> notify_;
  std::deque<std::string> control_;  // serverInfo, (un)advertise, status: JSON text
  std::deque<std::string> data_;     // Message Data of one upstream message
  std::map<std::string, RunEntry> runs_;
  std::map<std::uint32_t, ChannelRef> channels_;
  std::map<std::uint32_t, Sub> subs_;
  std::uint32_t next_channel_ = 1;
  std::uint32_t next_turn_ = 0;  // round robin over subscriptions: the next id to serve
  bool dropped_ = false;
  bool finished_ = false;
  bool closed_ = false;
};

}  // namespace rollout::server::foxglove
