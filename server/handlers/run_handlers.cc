// The REST endpoints of runs (API.md, REST): parse, call one RunService function, format.
#include "rollout/api/json_parse.h"
#include "rollout/api/run_request.h"
#include "server/codec/run_json.h"
#include "server/handlers/handlers.h"
#include "server/handlers/run_requests.h"
#include "server/handlers/samples_stream.h"
#include "server/handlers/service_problem.h"
#include "server/net/content_coding.h"

namespace rollout::server::handlers {
namespace {

using net::http::status;
using net::MakeProblem;
using net::ProblemKind;

message_generator Fail(const RequestContext& ctx, const ServiceError& error) {
  return net::ErrorResponse(ctx.request, ToProblem(error));
}

message_generator Fail(const RequestContext& ctx, net::Problem problem) {
  return net::ErrorResponse(ctx.request, problem);
}

net::Problem NoSuchRun(const std::string& id) {
  return MakeProblem(ProblemKind::kNotFound, "no run with id '" + id + "'");
}

bool IsJsonMediaType(std::string_view content_type) {
  const std::string_view type = content_type.substr(0, content_type.find(';'));
  std::string lower;
  for (char c : type) {
    if (c != ' ') lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return lower == "application/json" || (lower.size() > 5 && lower.ends_with("+json"));
}

}  // namespace

message_generator SubmitRun(RunService& service, const RequestContext& ctx) {
  const auto content_type = ctx.request[net::http::field::content_type];
  if (!content_type.empty() && !IsJsonMediaType(content_type)) {
    return Fail(ctx, MakeProblem(ProblemKind::kUnsupportedMedia,
                                 "the body must be application/json"));
  }
  api::JsonParseError parse_error;
  const std::optional<api::Json> body = api::ParseJson(ctx.request.body(), parse_error);
  if (!body) return Fail(ctx, net::JsonProblem(parse_error));
  std::vector<api::FieldError> errors;
  auto request = api::ParseRunRequest(*body, errors);
  if (!request) {
    std::string detail = "invalid run request";
    if (!errors.empty()) detail += ": " + errors.front().pointer + " " + errors.front().message;
    return Fail(ctx, MakeProblem(ProblemKind::kInvalid, detail, std::move(errors)));
  }
  auto run = service.Submit(ToSubmitRequest(std::move(*request)));
  if (!run.ok()) return Fail(ctx, run.error());
  auto res = net::JsonResponse(ctx.request, status::accepted, ToJson(*run));
  res.set(net::http::field::location, "/api/runs/" + run->id);
  return res;
}

message_generator ListRuns(RunService& service, const RequestContext& ctx) {
  auto filter = ParseRunFilter(ctx.target.query);
  if (!filter.ok()) return Fail(ctx, filter.error());
  auto page = service.List(*filter);
  if (!page.ok()) return Fail(ctx, ForRunsQuery(page.error()));
  api::Json runs = api::Json::array();
  for (const auto& r : page->runs) runs.push_back(ToJson(r));
  api::Json next =
      page->next_before_seq ? api::Json(EncodeCursor(*page->next_before_seq)) : api::Json();
  return net::JsonResponse(ctx.request, status::ok, {{"runs", runs}, {"next_cursor", next}});
}

message_generator GetRun(RunService& service, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return Fail(ctx, NoSuchRun(id));
  auto text = service.GetJson(id);
  if (!text.ok()) return Fail(ctx, text.error());
  return net::TextResponse(ctx.request, status::ok, "application/json", **text);
}

message_generator GetSamples(RunService& service, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return Fail(ctx, NoSuchRun(id));
  std::string format = "json";
  if (auto it = ctx.target.query.find("format"); it != ctx.target.query.end()) {
    format = it->second;
    if (format != "json" && format != "csv" && format != "mcap" && format != "arrow") {
      return Fail(ctx, ServiceError::InvalidField("/format", "must be json, csv, mcap or arrow"));
    }
  }
  auto query = ParseSamplesQuery(ctx.target.query);
  if (!query.ok()) return Fail(ctx, query.error());
  // gzip when Accept-Encoding allows it (RFC 9110, 12.5.3); Vary either way, so a cache keeps
  // the two codings apart. MCAP is never content-coded: a reader seeks in it by its summary's
  // offsets.
  const bool gzip = format != "mcap" &&
                    net::ChooseContentCoding(ctx.request[net::http::field::accept_encoding]) ==
                        net::ContentCoding::kGzip;
  // Every format: decided before a row is read (the value cap included), then streamed page by
  // page, gzip-coded piece by piece when accepted.
  auto plan = service.PlanSamples(id, *query);
  if (!plan.ok()) return Fail(ctx, plan.error());
  SamplePager pager = service.OpenSamples(std::move(*plan));
  if (auto primed = pager.Prime(); !primed.ok()) return Fail(ctx, primed.error());
  std::shared_ptr<net::ChunkSource> source = MakeSamplesSource(format, std::move(pager));
  if (gzip) source = std::make_shared<net::GzipSource>(std::move(source));
  auto res = net::StreamResponse(ctx.request, status::ok, std::move(source));
  res.set(net::http::field::vary, "Accept-Encoding");
  if (gzip) res.set(net::http::field::content_encoding, "gzip");
  if (format != "json") {
    const char* extension = format == "csv" ? ".csv" : format == "mcap" ? ".mcap" : ".arrows";
    res.set(net::http::field::content_disposition, "inline; filename=\"" + id + extension + "\"");
  }
  return res;
}

message_generator GetEvents(RunService& service, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return Fail(ctx, NoSuchRun(id));
  auto events = service.Events(id);
  if (!events.ok()) return Fail(ctx, events.error());
  api::Json list = api::Json::array();
  for (const auto& e : *events) list.push_back(api::ToJson(e));
  return net::JsonResponse(ctx.request, status::ok, {{"run", id}, {"events", list}});
}

message_generator CancelRun(RunService& service, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return Fail(ctx, NoSuchRun(id));
  auto run = service.Cancel(id);
  if (!run.ok()) return Fail(ctx, run.error());
  // A running run stops within one step: 202 says the cancel is under way.
  const bool pending = run->status == RunStatus::kRunning;
  return net::JsonResponse(ctx.request, pending ? status::accepted : status::ok, ToJson(*run));
}

message_generator DeleteRun(RunService& service, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return Fail(ctx, NoSuchRun(id));
  auto done = service.Delete(id);
  if (!done.ok()) return Fail(ctx, done.error());
  net::StringResponse res{status::no_content, ctx.request.version()};
  res.keep_alive(ctx.request.keep_alive());
  res.prepare_payload();
  return res;
}

}  // namespace rollout::server::handlers
