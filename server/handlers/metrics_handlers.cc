// GET /metrics: the server's counters and gauges in the Prometheus text format (README,
// "Metrics"). Every value is read from memory: a scrape never touches the database.
#include "server/handlers/handlers.h"
#include "server/handlers/prometheus_text.h"
#include "server/stream/subscription.h"

#ifndef ROLLOUT_VERSION
#define ROLLOUT_VERSION "0.0.0"
#endif

namespace rollout::server::handlers {
namespace {

void RunFamilies(RunService& service, PrometheusText& out) {
  out.Family("rollout_runs_active", "gauge", "Runs of this server now queued or running.")
      .Sample("rollout_runs_active", {{"status", "queued"}}, static_cast<double>(service.queued()))
      .Sample("rollout_runs_active", {{"status", "running"}}, static_cast<double>(service.running()));
  const RunMetrics& m = service.metrics();
  out.Family("rollout_runs_finished_total", "counter",
             "Runs that ended on this server since it started, by final status.");
  for (RunStatus status : kFinalStatuses) {
    out.Sample("rollout_runs_finished_total", {{"status", ToString(status)}},
               static_cast<double>(m.finished(status)));
  }
  out.Family("rollout_simulated_seconds_total", "counter",
             "Simulated time of the runs that ended, in seconds (its rate is simulated seconds "
             "per wall second).")
      .Sample("rollout_simulated_seconds_total", {}, m.simulated_seconds());
  out.Family("rollout_claims_total", "counter", "Queued runs taken by a worker of this server.")
      .Sample("rollout_claims_total", {}, static_cast<double>(m.claims()));
  out.Family("rollout_lease_expiries_total", "counter",
             "Replicas whose lease ran out, expired by this server (their runs handed back).")
      .Sample("rollout_lease_expiries_total", {}, static_cast<double>(m.lease_expiries()));
}

void WorkerFamilies(RunService& service, PrometheusText& out) {
  const RunServiceOptions& o = service.options();
  out.Family("rollout_queue_depth", "gauge", "Runs waiting in a job queue.")
      .Sample("rollout_queue_depth", {{"queue", "batch"}},
              static_cast<double>(service.queue_depth(false)))
      .Sample("rollout_queue_depth", {{"queue", "live"}},
              static_cast<double>(service.queue_depth(true)));
  out.Family("rollout_workers", "gauge", "Simulation workers, by pool.")
      .Sample("rollout_workers", {{"pool", "batch"}}, o.workers)
      .Sample("rollout_workers", {{"pool", "live"}}, o.live_workers);
  out.Family("rollout_workers_busy", "gauge", "Simulation workers executing a run, by pool.")
      .Sample("rollout_workers_busy", {{"pool", "batch"}}, service.busy_workers(false))
      .Sample("rollout_workers_busy", {{"pool", "live"}}, service.busy_workers(true));
}

void StoreFamilies(RunService& service, PrometheusText& out) {
  const RunMetrics& m = service.metrics();
  out.Family("rollout_store_write_seconds", "histogram",
             "Latency of the run store's writes, by operation, in seconds.");
  for (StoreWrite write : kStoreWrites) {
    out.Histogram("rollout_store_write_seconds", {{"op", ToString(write)}}, m.store_latency(write));
  }
  out.Family("rollout_store_write_failures_total", "counter",
             "Store writes that failed (the database unavailable, full or damaged), by operation.");
  for (StoreWrite write : kStoreWrites) {
    out.Sample("rollout_store_write_failures_total", {{"op", ToString(write)}},
               static_cast<double>(m.store_failures(write)));
  }
  const StoreHealth health = service.store().Health();
  out.Family("rollout_database_damaged", "gauge",
             "1 once a read found stored data it could not trust (GET /api/health says what).")
      .Sample("rollout_database_damaged", {}, health.damaged ? 1.0 : 0.0);
  out.Family("rollout_unstored_final_records", "gauge",
             "Final records the store refused, held in memory and retried.")
      .Sample("rollout_unstored_final_records", {},
              static_cast<double>(service.unstored_finals()));
}

void StreamFamilies(PrometheusText& out) {
  out.Family("rollout_stream_subscribers", "gauge",
             "Open WebSocket streams (run viewers, /api/stream, study streams).")
      .Sample("rollout_stream_subscribers", {}, static_cast<double>(Subscription::open_count()));
  out.Family("rollout_stream_dropped_total", "counter",
             "WebSocket streams dropped because their client did not keep up.")
      .Sample("rollout_stream_dropped_total", {}, static_cast<double>(Subscription::dropped_count()));
}

}  // namespace

message_generator Metrics(const Deps& deps, const RequestContext& ctx) {
  PrometheusText out;
  out.Family("rollout_build_info", "gauge", "The server's version (always 1).")
      .Sample("rollout_build_info", {{"version", ROLLOUT_VERSION}}, 1.0);
  if (deps.service != nullptr) {
    RunFamilies(*deps.service, out);
    WorkerFamilies(*deps.service, out);
    StoreFamilies(*deps.service, out);
  }
  StreamFamilies(out);
  return net::TextResponse(ctx.request, net::http::status::ok, kPrometheusMediaType, out.text());
}

}  // namespace rollout::server::handlers
