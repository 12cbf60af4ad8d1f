#pragma once
// The handler functions behind routes.h (internal to server/handlers).
#include "server/handlers/routes.h"
#include "server/net/http_app.h"

namespace rollout::server::handlers {

using net::http::message_generator;
using net::RequestContext;

// meta_handlers.cc
message_generator Health(const Deps& deps, const RequestContext& ctx);
// metrics_handlers.cc
message_generator Metrics(const Deps& deps, const RequestContext& ctx);
message_generator OpenApi(const Deps& deps, const RequestContext& ctx);
message_generator ListScenarios(const RequestContext& ctx);
message_generator ListFigures(const Deps& deps, const RequestContext& ctx);
message_generator GetFigure(const Deps& deps, const RequestContext& ctx);
message_generator GetScenario(const RequestContext& ctx);

// run_handlers.cc
message_generator SubmitRun(RunService& service, const RequestContext& ctx);
message_generator ListRuns(RunService& service, const RequestContext& ctx);
message_generator GetRun(RunService& service, const RequestContext& ctx);
message_generator GetSamples(RunService& service, const RequestContext& ctx);
message_generator GetEvents(RunService& service, const RequestContext& ctx);
message_generator CancelRun(RunService& service, const RequestContext& ctx);
message_generator DeleteRun(RunService& service, const RequestContext& ctx);

// stream_handlers.cc
std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamRun(RunService& service,
                                                                     const RequestContext& ctx);
std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamLifecycle(
    RunService& service, const RequestContext& ctx);

// foxglove_handlers.cc
std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamFoxglove(
    RunService& service, const RequestContext& ctx);

}  // namespace rollout::server::handlers
