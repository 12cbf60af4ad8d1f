#include "server/foxglove/foxglove_source.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include <spdlog/spdlog.h>

#include "rollout/api/mcap_writer.h"
#include "rollout/core/scenario.h"
#include "server/codec/run_json.h"

namespace rollout::server::foxglove {
namespace {

using Json = api::Json;

std::string StringField(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::vector<core::ChannelInfo> ChannelsOf(const Json& run) {
  std::vector<core::ChannelInfo> out;
  auto it = run.find("channels");
  if (it == run.end() || !it->is_array()) return out;
  for (const Json& c : *it) {
    out.push_back({StringField(c, "name"), StringField(c, "unit"), StringField(c, "description")});
  }
  return out;
}

// The run's system scene bound to its channels and resolved parameters; null if the system has
// none or the run lacks what it needs (the run then has no scene topic).
std::shared_ptr<const core::SceneMapping> BindScene(const Json& run,
                                                    const std::vector<core::ChannelInfo>& ch) {
  const core::SystemScene* scene = core::FindSystemScene(StringField(run, "system"));
  const core::Scenario* scenario = core::FindScenario(StringField(run, "scenario"));
  if (scene == nullptr || scenario == nullptr) return nullptr;
  auto params_it = run.find("params");
  if (params_it == run.end()) return nullptr;
  std::vector<api::FieldError> errors;
  auto overrides = api::ParamsFromJson(*params_it, scenario->info, errors);
  if (!errors.empty()) return nullptr;
  auto params = core::ResolveParams(scenario->info, overrides);
  if (!params.ok()) return nullptr;
  auto bound = scene->bind(ch, *params);
  if (!bound.ok()) {
    spdlog::debug("foxglove: no scene for run {}: {}", StringField(run, "id"),
                  bound.status().message());
    return nullptr;
  }
  return *bound;
}

// The rows of a `frames` message (stream_messages.h: {"type":"frames","first_index":k,
// "rows":[[t,x1,...],...]}, numbers in shortest round-trip form or null), read with
// std::from_chars: a JSON library reads "-0" as the integer 0 and would lose the sign, and the
// rows must reach the client bit for bit. A row of another width, or anything unexpected, ends
// the scan (the message is ours, so that never happens).
template <class OnRow>
void ForEachFrameRow(std::string_view message, std::size_t width, OnRow on_row) {
  const std::size_t at = message.find("\"rows\":[");
  if (at == std::string_view::npos || width == 0) return;
  const char* p = message.data() + at + 8;
  const char* end = message.data() + message.size();
  std::vector<double> row(width);
  while (p < end && *p == '[') {
    ++p;
    std::size_t c = 0;
    while (p < end && *p != ']') {
      if (c >= width) return;
      if (end - p >= 4 && std::string_view(p, 4) == "null") {
        row[c++] = std::numeric_limits<double>::quiet_NaN();
        p += 4;
      } else {
        auto [next, ec] = std::from_chars(p, end, row[c]);
        if (ec != std::errc()) return;
        ++c;
        p = next;
      }
      if (p < end && *p == ',') ++p;
    }
    if (p >= end || c != width) return;
    ++p;  // ']'
    on_row(row.data());
    if (p < end && *p == ',') ++p;
  }
}

bool IsFinishedStatus(const std::string& status) {
  auto parsed = ParseRunStatus(status);
  return parsed && IsFinished(*parsed);
}

}  // namespace

ServiceResult<std::shared_ptr<FoxgloveSource>> FoxgloveSource::Create(RunService& service,
                                                                      std::string session_id) {
  auto lifecycle = service.SubscribeLifecycle();
  if (!lifecycle.ok()) return lifecycle.error();
  auto source =
      std::make_shared<FoxgloveSource>(service, std::move(lifecycle).value(), std::move(session_id));
  // The running runs now; any that starts from here on arrives through the lifecycle stream.
  RunFilter filter;
  filter.statuses = {RunStatus::kRunning};
  filter.limit = 500;
  for (int page = 0; page < 64; ++page) {  // bounded: the live and batch workers run < 200 runs
    auto runs = service.List(filter);
    if (!runs.ok()) break;
    for (const RunRecord& r : runs->runs) source->OnRunJson(ToJson(r));
    if (!runs->next_before_seq) break;
    filter.before_seq = runs->next_before_seq;
  }
  if (source->control_.size() == 1) source->control_.push_back(AdvertiseMessage({}));
  return source;
}

FoxgloveSource::FoxgloveSource(RunService& service, std::shared_ptr<Subscription> lifecycle,
                               std::string session_id)
    : service_(service), lifecycle_(std::move(lifecycle)) {
  control_.push_back(ServerInfoMessage("rollout", session_id));
}

void FoxgloveSource::SetNotify(std::function<void()> notify) {
  notify_ = notify;
  lifecycle_->SetNotify(notify);
  for (auto& [id, sub] : subs_) {
    if (!sub.ended) sub.upstream->SetNotify(notify);
  }
}

std::shared_ptr<const std::string> FoxgloveSource::PopFront(std::deque<std::string>& q) {
  auto m = std::make_shared<const std::string>(std::move(q.front()));
  q.pop_front();
  return m;
}

void FoxgloveSource::OnRunJson(const Json& run) {
  if (!run.is_object()) return;
  const std::string id = StringField(run, "id");
  const std::string status = StringField(run, "status");
  auto it = runs_.find(id);
  if (status == "running") {
    if (it == runs_.end()) Advertise(run);
  } else if (IsFinishedStatus(status) && it != runs_.end()) {
    it->second.ended = true;
    MaybeUnadvertise(it->second);
  }
}

void FoxgloveSource::Advertise(const Json& run) {
  RunEntry entry;
  entry.id = StringField(run, "id");
  entry.channels = ChannelsOf(run);
  if (entry.id.empty() || entry.channels.empty()) return;
  const std::string scenario = StringField(run, "scenario");
  entry.encoder = std::make_shared<const RowEncoder>(entry.channels);
  std::vector<ChannelAd> ads;
  ChannelAd samples;
  samples.id = entry.samples_channel = next_channel_++;
  samples.topic = "/rollout/" + entry.id + "/" + scenario;
  samples.schema_name = "rollout." + scenario;
  samples.schema = api::McapWriter::JsonSchema(entry.channels, samples.schema_name);
  ads.push_back(samples);
  channels_[samples.id] = {entry.id, false};
  entry.scene = BindScene(run, entry.channels);
  if (entry.scene) {
    ChannelAd scene;
    scene.id = entry.scene_channel = next_channel_++;
    scene.topic = samples.topic + "/scene";
    scene.schema_name = "foxglove.SceneUpdate";
    scene.schema = SceneUpdateSchema();
    ads.push_back(scene);
    channels_[scene.id] = {entry.id, true};
  }
  control_.push_back(AdvertiseMessage(ads));
  runs_[entry.id] = std::move(entry);
}

void FoxgloveSource::MaybeUnadvertise(RunEntry& entry) {
  if (!entry.ended || entry.open_subscriptions > 0) return;
  std::vector<std::uint32_t> ids = {entry.samples_channel};
  if (entry.scene_channel != 0) ids.push_back(entry.scene_channel);
  control_.push_back(UnadvertiseMessage(ids));
  for (std::uint32_t c : ids) channels_.erase(c);
  // Their subscriptions have all ended: forget them, so their ids are free again.
  for (auto it = subs_.begin(); it != subs_.end();) {
    it = it->second.run_id == entry.id ? subs_.erase(it) : std::next(it);
  }
  const std::string id = entry.id;
  runs_.erase(id);  // `entry` is gone from here on
}

void FoxgloveSource::EndSub(Sub& sub) {
  if (sub.ended) return;
  sub.ended = true;
  sub.upstream->SetNotify({});
  sub.upstream->Close();
  auto it = runs_.find(sub.run_id);
  if (it == runs_.end()) return;
  --it->second.open_subscriptions;
  MaybeUnadvertise(it->second);
}

void FoxgloveSource::Drop(const std::string& reason) {
  if (dropped_) return;
  dropped_ = true;
  finished_ = true;
  control_.clear();
  data_.clear();
  control_.push_back(StatusMessage(StatusLevel::kError, reason));
  lifecycle_->Close();
  for (auto& [id, sub] : subs_) {
    sub.upstream->SetNotify({});
    sub.upstream->Close();
  }
}

bool FoxgloveSource::dropped() {
  if (dropped_) return true;
  if (lifecycle_->drop_reason() == DropReason::kQueueFull) return true;
  for (auto& [id, sub] : subs_) {
    if (!sub.ended && sub.upstream->drop_reason() == DropReason::kQueueFull) return true;
  }
  return false;
}

void FoxgloveSource::OnRunMessage(std::uint32_t sub_id, Sub& sub, const std::string& message) {
  if (std::string_view(message).substr(0, 17) == R"({"type":"frames",)") {
    OnFrames(sub_id, sub, message);
    return;
  }
  Json m = Json::parse(message, nullptr, false);
  if (m.is_discarded() || !m.is_object()) return;
  const std::string type = StringField(m, "type");
  if (type == "dropped") {
    Drop("the client did not keep up with " + std::string(sub.scene ? "scene" : "samples") +
         " subscription " + std::to_string(sub_id) + ": " + StringField(m, "reason"));
    return;
  }
  if (type == "end") {
    EndSub(sub);
    return;
  }
  // meta, event, status: not part of these topics
}

void FoxgloveSource::OnFrames(std::uint32_t sub_id, const Sub& sub, const std::string& message) {
  auto run_it = runs_.find(sub.run_id);
  if (run_it == runs_.end()) return;
  const RunEntry& entry = run_it->second;
  std::vector<core::SceneEntity> entities;
  ForEachFrameRow(message, entry.channels.size(), [&](const double* row) {
    const std::uint64_t log_time = api::McapWriter::LogTimeNs(row[0]);
    if (sub.scene) {
      entry.scene->Describe(row, entities);
      data_.push_back(MessageData(sub_id, log_time, SceneUpdateJson(entities, row[0])));
    } else {
      data_.push_back(MessageData(sub_id, log_time, entry.encoder->Encode(row)));
    }
  });
}

std::shared_ptr<const std::string> FoxgloveSource::TryPop() {
  for (;;) {
    if (!control_.empty()) return PopFront(control_);
    if (dropped_ || closed_) return nullptr;
    if (Message m = lifecycle_->TryPop()) {
      Json j = Json::parse(*m, nullptr, false);
      const std::string type = j.is_object() ? StringField(j, "type") : "";
      if (type == "run") {
        OnRunJson(j["run"]);
      } else if (type == "dropped") {
        Drop("the client did not keep up with the run announcements: " + StringField(j, "reason"));
      }
      continue;
    }
    if (lifecycle_->finished()) {
      if (lifecycle_->drop_reason() == DropReason::kQueueFull) {
        Drop("the client did not keep up with the run announcements");
      } else {
        finished_ = true;  // the server is stopping
      }
      continue;
    }
    if (!data_.empty()) return PopFront(data_);
    // Round robin: one upstream message of the next subscription that has one.
    std::vector<std::uint32_t> order;
    for (auto it = subs_.lower_bound(next_turn_); it != subs_.end(); ++it) order.push_back(it->first);
    for (auto it = subs_.begin(); it != subs_.end() && it->first < next_turn_; ++it) {
      order.push_back(it->first);
    }
    bool took = false;
    for (std::uint32_t id : order) {
      auto it = subs_.find(id);
      if (it == subs_.end() || it->second.ended) continue;
      Sub& sub = it->second;
      if (Message m = sub.upstream->TryPop()) {
        next_turn_ = id + 1;
        OnRunMessage(id, sub, *m);
        took = true;
        break;
      }
      if (sub.upstream->finished()) {
        if (sub.upstream->drop_reason() == DropReason::kQueueFull) {
          Drop("the client did not keep up with subscription " + std::to_string(id));
          took = true;
          break;
        }
        EndSub(sub);  // ended without `end` (a run discarded before it was stored)
        took = true;
        break;
      }
    }
    if (!took) return nullptr;
  }
}

std::optional<std::string> FoxgloveSource::OnClientMessage(const std::string& text,
                                                           bool /*authorized*/) {
  if (dropped_ || closed_) return std::nullopt;
  ClientOp op = ParseClientMessage(text);
  if (auto* error = std::get_if<ClientError>(&op)) {
    return StatusMessage(StatusLevel::kError, error->message);
  }
  std::vector<std::string> problems;
  if (auto* subscribe = std::get_if<Subscribe>(&op)) {
    for (const auto& [id, channel] : subscribe->subscriptions) {
      const std::string what = "subscription " + std::to_string(id) + " to channel " +
                               std::to_string(channel) + ": ";
      if (subs_.count(id) != 0) {
        problems.push_back(what + "the id is already in use");
        continue;
      }
      auto ch = channels_.find(channel);
      if (ch == channels_.end()) {
        problems.push_back(what + "no such channel (not advertised, or unadvertised)");
        continue;
      }
      bool twice = false;
      for (const auto& [other_id, other] : subs_) {
        twice = twice || other.channel == channel;
      }
      if (twice) {
        problems.push_back(what + "this client already subscribes to the channel");
        continue;
      }
      if (subs_.size() >= kMaxSubscriptions) {
        problems.push_back(what + "at most " + std::to_string(kMaxSubscriptions) +
                           " subscriptions per connection");
        continue;
      }
      auto upstream = service_.SubscribeRun(ch->second.run_id);
      if (!upstream.ok()) {
        problems.push_back(what + upstream.error().message);
        continue;
      }
      Sub sub;
      sub.channel = channel;
      sub.run_id = ch->second.run_id;
      sub.scene = ch->second.scene;
      sub.upstream = std::move(upstream).value();
      ++runs_.at(sub.run_id).open_subscriptions;
      auto& placed = subs_[id] = std::move(sub);
      if (notify_) placed.upstream->SetNotify(notify_);
    }
  } else if (auto* unsubscribe = std::get_if<Unsubscribe>(&op)) {
    for (std::uint32_t id : unsubscribe->subscription_ids) {
      auto it = subs_.find(id);
      if (it == subs_.end()) {
        problems.push_back("unsubscribe " + std::to_string(id) + ": no such subscription");
        continue;
      }
      // Messages of it already converted are not sent any more.
      std::deque<std::string> kept;
      for (auto& d : data_) {
        std::uint32_t owner = 0;
        for (int b = 0; b < 4; ++b) {
          owner |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(d[1 + b])) << (8 * b);
        }
        if (owner != id) kept.push_back(std::move(d));
      }
      data_.swap(kept);
      Sub sub = std::move(it->second);
      subs_.erase(it);
      EndSub(sub);
    }
  }
  if (problems.empty()) return std::nullopt;
  std::string message;
  for (const auto& p : problems) message += (message.empty() ? "" : "; ") + p;
  return StatusMessage(StatusLevel::kError, message);
}

std::optional<std::string> FoxgloveSource::OnClientBinaryMessage(const std::string& /*data*/) {
  return StatusMessage(StatusLevel::kError,
                       "binary client messages need the clientPublish or services capability, "
                       "which this server does not offer");
}

void FoxgloveSource::Close() {
  if (closed_) return;
  closed_ = true;
  notify_ = nullptr;
  lifecycle_->SetNotify({});
  lifecycle_->Close();
  for (auto& [id, sub] : subs_) {
    sub.upstream->SetNotify({});
    sub.upstream->Close();
  }
}

}  // namespace rollout::server::foxglove
