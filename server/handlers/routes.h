#pragma once
// Every endpoint of API.md, registered on an HttpApp. Handlers are thin (STYLE.md 9): parse the
// request, call one RunService (or registry) function, format the answer.
//   GET    /api/health                      {status, version, queued, running}
//   GET    /api/openapi.json                the contract (api/openapi.json)
//   GET    /api/scenarios                   {scenarios: [scenario...]}
//   GET    /api/scenarios/{id}              scenario with its default layout (channels, ...)
//   POST   /api/runs                        202 + Location, the run
//   GET    /api/runs                        {runs: [...], next_cursor}
//   GET    /api/runs/{id}                   the run
//   GET    /api/runs/{id}/samples           format=json|csv, channels, every, from, to
//   GET    /api/runs/{id}/events            {run, events: [...]}
//   POST   /api/runs/{id}/cancel            the run (202 while the cancel is pending)
//   DELETE /api/runs/{id}                   204
//   WS     /api/runs/{id}/stream            meta, frames, event, status, end; client commands
//   WS     /api/stream                      run (and study) lifecycle announcements
//   WS     /foxglove                        Foxglove WebSocket protocol v1 (running runs)
//   GET    /api/figures                     {figures: [entry...]} (api/figures.json)
//   GET    /api/figures/{id}                one catalogue entry
//   /api/studies...                          study_handlers.cc
#include <memory>
#include <string>

#include "server/handlers/figure_catalogue.h"
#include "server/jobs/run_service.h"
#include "server/net/http_app.h"

namespace rollout::server {
class StudyService;
}

namespace rollout::server::handlers {

struct Deps {
  RunService* service = nullptr;  // not owned; outlives the app
  StudyService* studies = nullptr;  // not owned; null: no study routes
  std::string openapi_json;       // the document's text ("" -> 404)
  std::shared_ptr<const FigureCatalogue> figures;  // null: the catalogue was not found (404)
  std::string replica_id;         // GET /api/health's "replica"
};

void AddRoutes(net::HttpApp& app, const Deps& deps);
// The study routes (study_handlers.cc); AddRoutes calls it when deps.studies is set.
void AddStudyRoutes(net::HttpApp& app, StudyService& studies);

// A run id as the store makes them ("r_" + digits + "_" + hex); anything else is a 404 without
// a store lookup. Exposed for tests.
bool IsPlausibleRunId(const std::string& id);

}  // namespace rollout::server::handlers
