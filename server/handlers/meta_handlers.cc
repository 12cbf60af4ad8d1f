// GET /api/health, /api/openapi.json, /api/scenarios[/{id}], /api/figures[/{id}], and the route
// table.
#include <mutex>

#include "server/handlers/handlers.h"

#ifndef ROLLOUT_VERSION
#define ROLLOUT_VERSION "0.0.0"
#endif

namespace rollout::server::handlers {
namespace {

using net::http::status;

// A scenario's default channel layout (built once with default parameters; the viewer learns
// the channels before any run).
const api::Json& DefaultLayout(const core::Scenario& scenario) {
  static std::mutex mutex;
  static std::map<std::string, api::Json> cache;
  std::lock_guard lock(mutex);
  auto it = cache.find(scenario.info.id);
  if (it == cache.end()) {
    api::Json layout = nullptr;
    auto model = core::BuildScenario(scenario.info.id, {});
    if (model.ok()) layout = api::ToJson(model->Layout());
    it = cache.emplace(scenario.info.id, std::move(layout)).first;
  }
  return it->second;
}

}  // namespace

message_generator Health(const Deps& deps, const RequestContext& ctx) {
  api::Json body = {{"status", "ok"}, {"version", ROLLOUT_VERSION}, {"replica", deps.replica_id}};
  auto code = status::ok;
  if (deps.service != nullptr) {
    body["queued"] = deps.service->queued();
    body["running"] = deps.service->running();
    // What the store's reads found (no I/O here). A damaged database still serves its other
    // runs, so the answer stays 200, "degraded".
    const StoreHealth db = deps.service->store().Health();
    body["database"] = {{"status", db.damaged ? "damaged" : "ok"},
                        {"damaged_reads", db.damaged_reads}};
    if (db.damaged) {
      body["status"] = "degraded";
      body["database"]["problem"] = db.problem;
    }
    // Runs that ended while the store refused writes: served from memory, retried every second.
    const std::size_t unstored = deps.service->unstored_finals();
    body["database"]["unstored_final_records"] = unstored;
    if (unstored > 0) body["status"] = "degraded";
    // READINESS: one trivial query. A replica whose database cannot be reached answers 503, so
    // a load balancer sends its requests elsewhere; the process itself is alive (it answered).
    if (auto reached = deps.service->store().Ping(); reached.ok()) {
      body["database"]["reachable"] = true;
    } else {
      body["database"]["reachable"] = false;
      body["database"]["unreachable_reason"] = reached.error().message;
      body["status"] = "unavailable";
      code = status::service_unavailable;
    }
  }
  return net::JsonResponse(ctx.request, code, body);
}

message_generator OpenApi(const Deps& deps, const RequestContext& ctx) {
  if (deps.openapi_json.empty()) {
    return net::ErrorResponse(ctx.request, net::MakeProblem(net::ProblemKind::kNotFound,
                                                            "the OpenAPI document was not found "
                                                            "at start-up"));
  }
  return net::TextResponse(ctx.request, status::ok, "application/json", deps.openapi_json);
}

message_generator ListFigures(const Deps& deps, const RequestContext& ctx) {
  if (!deps.figures) {
    return net::ErrorResponse(ctx.request, net::MakeProblem(net::ProblemKind::kNotFound,
                                                            "the figure catalogue was not found "
                                                            "at start-up"));
  }
  return net::TextResponse(ctx.request, status::ok, "application/json", deps.figures->list_json);
}

message_generator GetFigure(const Deps& deps, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (deps.figures) {
    if (const auto it = deps.figures->entries.find(id); it != deps.figures->entries.end()) {
      return net::TextResponse(ctx.request, status::ok, "application/json", it->second);
    }
  }
  return net::ErrorResponse(
      ctx.request, net::MakeProblem(net::ProblemKind::kNotFound, "no figure '" + id + "'"));
}

message_generator ListScenarios(const RequestContext& ctx) {
  api::Json list = api::Json::array();
  for (const auto& s : core::Scenarios()) list.push_back(api::ToJson(s.info));
  return net::JsonResponse(ctx.request, status::ok, {{"scenarios", list}});
}

message_generator GetScenario(const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  const core::Scenario* scenario = core::FindScenario(id);
  if (scenario == nullptr) {
    return net::ErrorResponse(
        ctx.request, net::MakeProblem(net::ProblemKind::kNotFound, "no scenario '" + id + "'"));
  }
  api::Json body = api::ToJson(scenario->info);
  body["layout"] = DefaultLayout(*scenario);
  return net::JsonResponse(ctx.request, status::ok, body);
}

void AddRoutes(net::HttpApp& app, const Deps& deps) {
  RunService& service = *deps.service;
  app.Get("/api/health", [deps](const RequestContext& c) { return Health(deps, c); });
  app.Get("/metrics", [deps](const RequestContext& c) { return Metrics(deps, c); });
  app.Get("/api/openapi.json", [deps](const RequestContext& c) { return OpenApi(deps, c); });
  app.Get("/api/scenarios", ListScenarios);
  app.Get("/api/scenarios/{id}", GetScenario);
  app.Get("/api/figures", [deps](const RequestContext& c) { return ListFigures(deps, c); });
  app.Get("/api/figures/{id}", [deps](const RequestContext& c) { return GetFigure(deps, c); });
  app.Post("/api/runs", [&service](const RequestContext& c) { return SubmitRun(service, c); });
  app.Get("/api/runs", [&service](const RequestContext& c) { return ListRuns(service, c); });
  app.Get("/api/runs/{id}", [&service](const RequestContext& c) { return GetRun(service, c); });
  app.Delete("/api/runs/{id}",
             [&service](const RequestContext& c) { return DeleteRun(service, c); });
  app.Get("/api/runs/{id}/samples",
          [&service](const RequestContext& c) { return GetSamples(service, c); });
  app.Get("/api/runs/{id}/events",
          [&service](const RequestContext& c) { return GetEvents(service, c); });
  app.Post("/api/runs/{id}/cancel",
           [&service](const RequestContext& c) { return CancelRun(service, c); });
  app.WebSocket("/api/runs/{id}/stream",
                [&service](const RequestContext& c) { return StreamRun(service, c); });
  app.WebSocket("/api/stream",
                [&service](const RequestContext& c) { return StreamLifecycle(service, c); });
  app.WebSocket("/foxglove",
                [&service](const RequestContext& c) { return StreamFoxglove(service, c); });
  if (deps.studies != nullptr) AddStudyRoutes(app, *deps.studies);
}

bool IsPlausibleRunId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace rollout::server::handlers
