// The study endpoints (routes.h): parse, call one StudyService function, format.
//   POST   /api/studies[?dry_run=true]   202 + Location, the study (dry run: 200 {members})
//   GET    /api/studies                  {studies, next_cursor}: scenario, status, label, limit, cursor
//   GET    /api/studies/{id}             the study
//   GET    /api/studies/{id}/members     format=json|csv, sort, order=asc|desc, limit, cursor
//   POST   /api/studies/{id}/cancel      the study
//   DELETE /api/studies/{id}             204
//   WS     /api/studies/{id}/stream      meta, progress, member, end
#include <charconv>
#include <set>
#include <sstream>

#include "rollout/api/json_parse.h"
#include "rollout/api/study_spec.h"
#include "server/handlers/handlers.h"
#include "server/handlers/run_requests.h"
#include "server/handlers/service_problem.h"
#include "server/studies/study_service.h"

namespace rollout::server::handlers {
namespace {

using net::http::status;
using net::MakeProblem;
using net::ProblemKind;

message_generator StudyFailure(const RequestContext& ctx, const ServiceError& error) {
  return net::ErrorResponse(ctx.request, ToProblem(error));
}

message_generator StudyFailure(const RequestContext& ctx, net::Problem problem) {
  return net::ErrorResponse(ctx.request, std::move(problem));
}

net::Problem InvalidQuery(const std::string& name, const std::string& message) {
  return MakeProblem(ProblemKind::kInvalid, "invalid query: /" + name + " " + message,
                     {{"/" + name, message}});
}

std::optional<std::int64_t> ParseCount(const std::string& text) {
  std::int64_t v = 0;
  if (text.empty() || text.size() > 18) return std::nullopt;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<net::Problem> UnknownQuery(const std::map<std::string, std::string>& query,
                                         const std::set<std::string>& known) {
  for (const auto& [name, value] : query) {
    if (known.count(name) == 0) return InvalidQuery(name, "unknown query parameter");
  }
  return std::nullopt;
}

bool IsJsonBody(std::string_view content_type) {
  std::string lower;
  for (char c : content_type.substr(0, content_type.find(';'))) {
    if (c != ' ') lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return content_type.empty() || lower == "application/json" ||
         (lower.size() > 5 && lower.ends_with("+json"));
}

message_generator SubmitStudy(StudyService& studies, const RequestContext& ctx) {
  if (!IsJsonBody(ctx.request[net::http::field::content_type])) {
    return StudyFailure(ctx, MakeProblem(ProblemKind::kUnsupportedMedia, "the body must be application/json"));
  }
  if (auto bad = UnknownQuery(ctx.target.query, {"dry_run"})) return StudyFailure(ctx, *bad);
  bool dry_run = false;
  if (auto it = ctx.target.query.find("dry_run"); it != ctx.target.query.end()) {
    if (it->second != "true" && it->second != "false") {
      return StudyFailure(ctx, InvalidQuery("dry_run", "must be true or false"));
    }
    dry_run = it->second == "true";
  }
  api::JsonParseError parse_error;
  const std::optional<api::Json> body = api::ParseJson(ctx.request.body(), parse_error);
  if (!body) return StudyFailure(ctx, net::JsonProblem(parse_error));
  std::vector<api::FieldError> errors;
  auto spec = api::ParseStudySpec(*body, errors, studies.limits());
  if (!spec) {
    std::string detail = "invalid study";
    if (!errors.empty()) detail += ": " + errors.front().pointer + " " + errors.front().message;
    return StudyFailure(ctx, MakeProblem(ProblemKind::kInvalid, detail, std::move(errors)));
  }
  if (dry_run) return net::JsonResponse(ctx.request, status::ok, {{"members", spec->members()}});
  auto study = studies.Submit(*spec);
  if (!study.ok()) return StudyFailure(ctx, study.error());
  auto res = net::JsonResponse(ctx.request, status::accepted, *study);
  res.set(net::http::field::location, "/api/studies/" + (*study)["id"].get<std::string>());
  return res;
}

message_generator ListStudies(StudyService& studies, const RequestContext& ctx) {
  const auto& q = ctx.target.query;
  if (auto bad = UnknownQuery(q, {"scenario", "status", "label", "limit", "cursor"})) {
    return StudyFailure(ctx, *bad);
  }
  StudyFilter f;
  if (auto it = q.find("scenario"); it != q.end()) f.scenario = it->second;
  if (auto it = q.find("label"); it != q.end()) f.label = it->second;
  if (auto it = q.find("status"); it != q.end()) {
    std::stringstream s(it->second);
    std::string item;
    while (std::getline(s, item, ',')) {
      const auto status = ParseStudyStatus(item);
      if (!status) {
        return StudyFailure(ctx, InvalidQuery("status", "unknown status '" + item +
                                                    "' (queued, running, succeeded, failed, cancelled)"));
      }
      f.statuses.push_back(*status);
    }
  }
  if (auto it = q.find("limit"); it != q.end()) {
    auto n = ParseCount(it->second);
    if (!n || *n < 1 || *n > 500) return StudyFailure(ctx, InvalidQuery("limit", "must be an integer in 1..500"));
    f.limit = static_cast<int>(*n);
  }
  if (auto it = q.find("cursor"); it != q.end()) {
    auto seq = DecodeCursor(it->second);
    if (!seq) return StudyFailure(ctx, InvalidQuery("cursor", "not a cursor this server gave"));
    f.before_seq = *seq;
  }
  auto page = studies.List(f);
  if (!page.ok()) return StudyFailure(ctx, page.error());
  api::Json list = api::Json::array();
  for (auto& j : page->studies) list.push_back(std::move(j));
  return net::JsonResponse(
      ctx.request, status::ok,
      {{"studies", list},
       {"next_cursor", page->next_before_seq ? api::Json(EncodeCursor(*page->next_before_seq))
                                             : api::Json()}});
}

net::Problem NoSuchStudy(const std::string& id) {
  return MakeProblem(ProblemKind::kNotFound, "no study with id '" + id + "'");
}

message_generator GetStudy(StudyService& studies, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return StudyFailure(ctx, NoSuchStudy(id));
  auto study = studies.Get(id);
  if (!study.ok()) return StudyFailure(ctx, study.error());
  return net::JsonResponse(ctx.request, status::ok, *study);
}

message_generator GetStudyMembers(StudyService& studies, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return StudyFailure(ctx, NoSuchStudy(id));
  const auto& q = ctx.target.query;
  if (auto bad = UnknownQuery(q, {"format", "sort", "order", "limit", "cursor"})) return StudyFailure(ctx, *bad);
  bool csv = false;
  if (auto it = q.find("format"); it != q.end()) {
    if (it->second != "json" && it->second != "csv") {
      return StudyFailure(ctx, InvalidQuery("format", "must be json or csv"));
    }
    csv = it->second == "csv";
  }
  StudyMembersQuery mq;
  mq.limit = csv ? studies.options().max_members : 100;
  if (auto it = q.find("sort"); it != q.end()) mq.sort = it->second;
  if (auto it = q.find("order"); it != q.end()) {
    if (it->second != "asc" && it->second != "desc") {
      return StudyFailure(ctx, InvalidQuery("order", "must be asc or desc"));
    }
    mq.descending = it->second == "desc";
  }
  if (auto it = q.find("limit"); it != q.end()) {
    auto n = ParseCount(it->second);
    if (!n || *n < 1 || *n > 100'000) {
      return StudyFailure(ctx, InvalidQuery("limit", "must be an integer in 1..100000"));
    }
    mq.limit = *n;
  }
  if (auto it = q.find("cursor"); it != q.end()) {
    auto offset = DecodeCursor(it->second);
    if (!offset || *offset < 0) return StudyFailure(ctx, InvalidQuery("cursor", "not a cursor this server gave"));
    mq.offset = *offset;
  }
  auto page = studies.Members(id, mq);
  if (!page.ok()) {
    // The service's refusal names its argument (`sort`), the query parameter of that name.
    if (const ServiceError& e = page.error(); e.kind == ServiceError::Kind::kInvalid &&
                                              !e.argument.empty()) {
      return StudyFailure(ctx, InvalidQuery(e.argument, e.message.substr(e.argument.size() + 1)));
    }
    return StudyFailure(ctx, page.error());
  }
  if (csv) {
    std::ostringstream out;
    api::WriteMembersCsvHeader(
        out,
        {"rollout study " + page->study.id + " of " + page->study.scenario + ": " +
         std::to_string(page->study.members) + " members, status " +
         ToString(page->study.status)},
        page->columns);
    for (const auto& r : page->rows) api::WriteMembersCsvRow(out, r, page->columns);
    return net::TextResponse(ctx.request, status::ok, "text/csv; charset=utf-8", out.str());
  }
  api::Json cols = api::Json::array();
  for (const auto& c : page->columns) cols.push_back({{"name", c.name}, {"unit", c.unit}});
  api::Json rows = api::Json::array();
  for (const auto& r : page->rows) rows.push_back(api::MemberRowJson(r, page->columns));
  return net::JsonResponse(
      ctx.request, status::ok,
      {{"columns", cols},
       {"rows", rows},
       {"next_cursor", page->next_offset >= 0 ? api::Json(EncodeCursor(page->next_offset)) : api::Json()}});
}

message_generator CancelStudy(StudyService& studies, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return StudyFailure(ctx, NoSuchStudy(id));
  auto study = studies.Cancel(id);
  if (!study.ok()) return StudyFailure(ctx, study.error());
  return net::JsonResponse(ctx.request, status::ok, *study);
}

message_generator DeleteStudy(StudyService& studies, const RequestContext& ctx) {
  const std::string& id = ctx.params.at("id");
  if (!IsPlausibleRunId(id)) return StudyFailure(ctx, NoSuchStudy(id));
  auto done = studies.Delete(id);
  if (!done.ok()) return StudyFailure(ctx, done.error());
  net::StringResponse res{status::no_content, ctx.request.version()};
  res.keep_alive(ctx.request.keep_alive());
  res.prepare_payload();
  return res;
}

// The study's Subscription as a WebSocket source; it takes no commands.
class StudySource final : public net::WsSource {
 public:
  explicit StudySource(std::shared_ptr<Subscription> s) : sub_(std::move(s)) {}
  void SetNotify(std::function<void()> notify) override { sub_->SetNotify(std::move(notify)); }
  std::shared_ptr<const std::string> TryPop() override { return sub_->TryPop(); }
  bool finished() override { return sub_->finished(); }
  bool dropped() override { return sub_->drop_reason() == DropReason::kQueueFull; }
  std::optional<std::string> OnClientMessage(const std::string& /*text*/, bool /*authorized*/) override {
    return api::Json{{"type", "error"}, {"code", "invalid"},
                     {"message", "this stream takes no commands"}, {"errors", api::Json::array()}}
        .dump();
  }
  void Close() override { sub_->Close(); }

 private:
  std::shared_ptr<Subscription> sub_;
};

}  // namespace

void AddStudyRoutes(net::HttpApp& app, StudyService& studies) {
  app.Post("/api/studies", [&studies](const RequestContext& c) { return SubmitStudy(studies, c); });
  app.Get("/api/studies", [&studies](const RequestContext& c) { return ListStudies(studies, c); });
  app.Get("/api/studies/{id}", [&studies](const RequestContext& c) { return GetStudy(studies, c); });
  app.Delete("/api/studies/{id}",
             [&studies](const RequestContext& c) { return DeleteStudy(studies, c); });
  app.Get("/api/studies/{id}/members",
          [&studies](const RequestContext& c) { return GetStudyMembers(studies, c); });
  app.Post("/api/studies/{id}/cancel",
           [&studies](const RequestContext& c) { return CancelStudy(studies, c); });
  app.WebSocket("/api/studies/{id}/stream",
                [&studies](const RequestContext& c)
                    -> std::variant<std::shared_ptr<net::WsSource>, net::Problem> {
                  const std::string& id = c.params.at("id");
                  if (!IsPlausibleRunId(id)) return NoSuchStudy(id);
                  auto sub = studies.Subscribe(id);
                  if (!sub.ok()) return ToProblem(sub.error());
                  return std::make_shared<StudySource>(std::move(sub).value());
                });
}

}  // namespace rollout::server::handlers
