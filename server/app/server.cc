#include "server/app/server.h"

#include <fstream>
#include <sstream>

#include <unistd.h>

#include <spdlog/spdlog.h>

#include "server/handlers/routes.h"
#include "server/store/db_uri.h"
#include "server/app/stale_replicas.h"
#include "server/store/postgres_run_claims.h"
#include "server/store/postgres_run_store.h"
#include "server/store/sqlite_run_store.h"
#include "server/studies/postgres_study_store.h"
#include "server/studies/sqlite_study_store.h"
#include "server/studies/study_service.h"

namespace rollout::server::app {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The store --db names (store/db_uri.h): a SQLite file or a PostgreSQL URI.
ServiceResult<std::shared_ptr<RunStore>> OpenStore(const Config& config) {
  auto uri = ParseDbUri(config.db);
  if (!uri.ok()) return uri.error();
  if (uri->kind == DbUri::Kind::kPostgres) {
    PostgresStoreOptions options;
    options.max_db_bytes = config.max_db_bytes;
    options.owner = config.ReplicaId();
    auto store = PostgresRunStore::Open(uri->target, options);
    if (!store.ok()) return store.error();
    return std::shared_ptr<RunStore>(std::move(store).value());
  }
  SqliteStoreOptions options;
  // One server per database file (database_lock.h): refused before recovery touches it.
  options.exclusive = true;
  options.max_db_bytes = config.max_db_bytes;
  auto store = SqliteRunStore::Open(uri->target, options);
  if (!store.ok()) return store.error();
  return std::shared_ptr<RunStore>(std::move(store).value());
}

// The studies' store in the run store's database (opened and migrated by OpenStore first).
ServiceResult<std::unique_ptr<StudyStore>> OpenStudyStore(const Config& config) {
  auto uri = ParseDbUri(config.db);
  if (!uri.ok()) return uri.error();
  if (uri->kind == DbUri::Kind::kPostgres) {
    auto store = PostgresStudyStore::Open(uri->target, config.ReplicaId());
    if (!store.ok()) return store.error();
    return std::unique_ptr<StudyStore>(std::move(store).value());
  }
  auto store = SqliteStudyStore::Open(uri->target);
  if (!store.ok()) return store.error();
  return std::unique_ptr<StudyStore>(std::move(store).value());
}

// Replicas share a PostgreSQL database's queue (store/run_claims.h); SQLite: none.
ServiceResult<std::shared_ptr<RunClaims>> OpenClaims(const Config& config) {
  auto uri = ParseDbUri(config.db);
  if (!uri.ok()) return uri.error();
  if (uri->kind != DbUri::Kind::kPostgres) return std::shared_ptr<RunClaims>();
  auto claims = PostgresRunClaims::Open(uri->target, config.ReplicaId(), config.LeaseMs());
  if (!claims.ok()) return claims.error();
  std::shared_ptr<RunClaims> shared(std::move(claims).value());
  if (config.replica_id.empty()) {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) == 0) {
      ExpireDeadLocalReplicas(*shared, host, config.ReplicaId());
    }
  }
  return shared;
}

}  // namespace

Server::Server(Config config) : config_(std::move(config)), ioc_(config_.io_threads) {}

ServiceResult<std::unique_ptr<Server>> Server::Start(const Config& config) {
  if (core::Status problem = config.Validate(); !problem.ok()) {
    return ServiceError::Invalid(OptionProblem(problem));
  }
  auto store = OpenStore(config);
  if (!store.ok()) return store.error();
  auto claims = OpenClaims(config);
  if (!claims.ok()) return claims.error();
  RunServiceOptions options;
  options.workers = config.workers;
  options.live_workers = config.live_workers;
  options.max_run_wall_s = config.max_run_wall_s;
  options.max_run_rows = config.max_run_rows;
  options.queue_capacity = config.queue_capacity;
  options.hub.subscriber_capacity = config.subscriber_queue;
  options.hub.max_subscribers_per_run = config.max_subscribers_per_run;
  auto service =
      RunService::Create(std::move(store).value(), options, std::move(claims).value());
  if (!service.ok()) return service.error();

  std::unique_ptr<Server> server(new Server(config));
  server->service_ = std::move(service).value();
  if (server->service_->claims() != nullptr) {
    auto uri = ParseDbUri(config.db);
    if (!uri.ok()) return uri.error();
    RunService* runs = server->service_.get();
    auto notices = PostgresRunNotices::Open(uri->target,
                                            [runs](const RunNotice& n) { runs->OnNotice(n); });
    if (!notices.ok()) return notices.error();
    server->notices_ = std::move(notices).value();
    runs->SetNoticeSender(server->notices_);
  }
  auto study_store = OpenStudyStore(config);
  if (!study_store.ok()) return study_store.error();
  StudyServiceOptions study_options;
  study_options.max_members = config.max_study_members;
  auto studies =
      StudyService::Create(*server->service_, std::move(study_store).value(), study_options);
  if (!studies.ok()) return studies.error();
  server->studies_ = std::move(studies).value();

  handlers::Deps deps;
  deps.service = server->service_.get();
  deps.studies = server->studies_.get();
  deps.openapi_json = ReadFile(config.OpenApiPath());
  deps.replica_id = config.ReplicaId();
  if (deps.openapi_json.empty()) {
    spdlog::warn("OpenAPI document not found at {}", config.OpenApiPath());
  }
  // A catalogue that is there but wrong is a deployment error: refuse to start rather than serve
  // entries that cannot be submitted. A missing one only leaves the gallery empty (404).
  if (const std::string figures = ReadFile(config.FiguresPath()); !figures.empty()) {
    std::string error;
    auto catalogue = handlers::ParseFigureCatalogue(figures, error);
    if (!catalogue) {
      return ServiceError::Unavailable("the figure catalogue " + config.FiguresPath() + ": " +
                                       error);
    }
    deps.figures = std::make_shared<const handlers::FigureCatalogue>(std::move(*catalogue));
  } else {
    spdlog::warn("figure catalogue not found at {}: /api/figures answers 404",
                 config.FiguresPath());
  }
  net::AccessPolicy access{config.token, config.allowed_origins, config.allowed_hosts};
  // The listen address is a name clients may use, unless it is a wildcard (0.0.0.0, ::).
  if (config.host != "0.0.0.0" && config.host != "::") access.allowed_hosts.push_back(config.host);
  auto app = std::make_shared<net::HttpApp>(access, config.limits,
                                            net::StaticFiles(config.web));
  handlers::AddRoutes(*app, deps);

  try {
    const auto address = net::asio::ip::make_address(config.host);
    server->listener_ = std::make_shared<net::Listener>(
        server->ioc_, net::tcp::endpoint(address, static_cast<unsigned short>(config.port)), app);
  } catch (const std::exception& e) {
    return ServiceError::Unavailable("cannot listen on " + config.host + ":" +
                                     std::to_string(config.port) + ": " + e.what());
  }
  server->port_ = server->listener_->port();
  server->listener_->Start();
  for (int i = 0; i < config.io_threads; ++i) {
    server->threads_.emplace_back([ioc = &server->ioc_] { ioc->run(); });
  }
  return server;
}

Server::~Server() { Stop(); }

void Server::Stop() {
  if (stopped_) return;
  stopped_ = true;
  if (listener_) listener_->Stop();
  // Simulations first: after this no worker publishes (and so wakes a session) any more.
  if (studies_) studies_->Shutdown();
  if (notices_) notices_->StopListening();  // no notice is delivered to a stopping service
  if (service_) service_->Shutdown();
  ioc_.stop();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

}  // namespace rollout::server::app
