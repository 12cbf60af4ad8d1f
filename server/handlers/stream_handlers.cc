// WS /api/runs/{id}/stream and /api/stream: adapt a Subscription (and the run's live controls)
// to the WebSocket session's WsSource.
#include "server/handlers/handlers.h"
#include "server/handlers/run_requests.h"
#include "server/handlers/service_problem.h"

namespace rollout::server::handlers {
namespace {

std::string ErrorMessage(const std::string& code, const std::string& message,
                         const std::vector<FieldError>& errors = {}) {
  api::Json errs = api::Json::array();
  for (const auto& e : errors) errs.push_back({{"pointer", e.pointer}, {"message", e.message}});
  return api::Json{{"type", "error"}, {"code", code}, {"message", message}, {"errors", errs}}
      .dump(-1, ' ', false, api::Json::error_handler_t::replace);
}

class SubscriptionSource : public net::WsSource {
 public:
  explicit SubscriptionSource(std::shared_ptr<Subscription> subscription)
      : subscription_(std::move(subscription)) {}
  void SetNotify(std::function<void()> notify) override {
    subscription_->SetNotify(std::move(notify));
  }
  std::shared_ptr<const std::string> TryPop() override { return subscription_->TryPop(); }
  // The subscription knows when it has ended (after `end`, a drop or Close()).
  bool finished() override { return subscription_->finished(); }
  bool dropped() override { return subscription_->drop_reason() == DropReason::kQueueFull; }
  std::optional<std::string> OnClientMessage(const std::string& /*text*/,
                                             bool /*authorized*/) override {
    return ErrorMessage("invalid", "this stream takes no commands");
  }
  void Close() override { subscription_->Close(); }

 protected:
  std::shared_ptr<Subscription> subscription_;
};

// A run's stream; client messages are live controls: pace, pause, resume, disturb, cancel.
class RunSource final : public SubscriptionSource {
 public:
  RunSource(RunService& service, std::string id, std::shared_ptr<Subscription> subscription)
      : SubscriptionSource(std::move(subscription)), service_(service), id_(std::move(id)) {}

  std::optional<std::string> OnClientMessage(const std::string& text, bool authorized) override {
    if (!authorized) {
      return ErrorMessage("unauthorized",
                          "commands need the bearer token (Authorization header or ?token=)");
    }
    auto command = ParseLiveCommand(text);
    if (!command.ok()) {
      return ErrorMessage(ToString(command.error().kind), command.error().message,
                          command.error().errors);
    }
    auto state = service_.Control(id_, *command);
    if (!state.ok()) {
      return ErrorMessage(ToString(state.error().kind), state.error().message,
                          state.error().errors);
    }
    return api::Json{{"type", "ack"},
                     {"status", ToString(state->status)},
                     {"t", state->t},
                     {"progress", state->progress},
                     {"paused", state->paused},
                     {"speed", state->speed}}
        .dump();
  }

 private:
  RunService& service_;
  const std::string id_;
};

}  // namespace

std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamRun(RunService& service,
                                                                     const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) {
    return net::MakeProblem(net::ProblemKind::kNotFound, "no run with id '" + id + "'");
  }
  auto subscription = service.SubscribeRun(id);
  if (!subscription.ok()) return ToProblem(subscription.error());
  return std::make_shared<RunSource>(service, id, std::move(subscription).value());
}

std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamLifecycle(
    RunService& service, const RequestContext& /*ctx*/) {
  auto subscription = service.SubscribeLifecycle();
  if (!subscription.ok()) return ToProblem(subscription.error());
  return std::make_shared<SubscriptionSource>(std::move(subscription).value());
}

}  // namespace rollout::server::handlers
