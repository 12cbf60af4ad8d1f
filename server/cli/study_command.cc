#include "server/cli/study_command.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "rollout/api/json_parse.h"
#include "rollout/api/study_members.h"
#include "rollout/api/study_spec.h"
#include "rollout/api/study_table.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace rollout::cli {
namespace {

using api::Json;

// Keeps only the end: the summary and the status (the samples are not needed for a study).
class SummaryOnlySink final : public core::Sink {
 public:
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& /*row*/) override {}
  void OnFinish(const core::SimStatus& /*status*/, const core::Summary& summary) override {
    summary_ = summary;
  }
  const core::Summary& summary() const { return summary_; }

 private:
  core::Summary summary_;
};

// One member, exactly as the server runs it (the same params, the same seed, so the same
// summary): build the model, simulate, keep the summary.
api::StudyMemberRow RunMember(const api::StudySpec& spec, const core::ScenarioInfo& info,
                              const std::vector<api::VariedColumn>& varied, std::int64_t index) {
  const api::StudyMember m = api::ExpandMember(spec, info, index);
  api::StudyMemberRow row;
  row.member = index;
  row.varied = api::VariedValues(varied, m);
  auto model = core::BuildScenario(spec.scenario, m.params);
  if (!model.ok()) {
    row.status = "failed";
    return row;
  }
  if (info.FindParam("seed") == nullptr) model->seed = m.seed;
  SummaryOnlySink sink;
  core::CancelToken token;
  const core::SimStatus status = core::Simulate(*model, sink, &token);
  row.status = status.ok() ? "succeeded" : "failed";
  row.summary = api::ToJson(sink.summary());
  return row;
}

void DrawProgress(std::int64_t done, std::int64_t total, std::int64_t failed, bool tty,
                  std::int64_t& last_line) {
  if (tty) {
    constexpr int kWidth = 30;
    const int filled = total > 0 ? static_cast<int>(kWidth * done / total) : kWidth;
    std::fprintf(stderr, "\r[%s%s] %lld/%lld members, %lld failed", std::string(filled, '=').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), static_cast<long long>(done),
                 static_cast<long long>(total), static_cast<long long>(failed));
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
    return;
  }
  // Plain lines: one per tenth of the study and the last one.
  const std::int64_t tenth = done * 10 / std::max<std::int64_t>(total, 1);
  if (tenth == last_line && done != total) return;
  last_line = tenth;
  std::fprintf(stderr, "rollout study: %lld/%lld members, %lld failed\n",
               static_cast<long long>(done), static_cast<long long>(total),
               static_cast<long long>(failed));
}

}  // namespace

int RunStudyCommand(const StudyCommandOptions& options) {
  std::ifstream in(options.spec_path);
  if (!in) {
    std::cerr << "rollout: cannot read '" << options.spec_path << "'\n";
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  api::JsonParseError parse_error;
  std::optional<Json> body = api::ParseJson(text.str(), parse_error);
  if (!body) {
    std::cerr << "rollout: " << options.spec_path << ": " << parse_error.message
              << (parse_error.pointer.empty() ? "" : " at " + parse_error.pointer) << "\n";
    return 2;
  }
  std::vector<api::FieldError> errors;
  api::StudyLimits limits;
  limits.max_members = options.max_members;
  std::optional<api::StudySpec> spec = api::ParseStudySpec(*body, errors, limits);
  if (!spec) {
    for (const auto& e : errors) {
      std::cerr << "rollout: " << options.spec_path << ": " << (e.pointer.empty() ? "/" : e.pointer)
                << ": " << e.message << "\n";
    }
    return 2;
  }
  const core::ScenarioInfo& info = core::FindScenario(spec->scenario)->info;
  const std::vector<api::VariedColumn> varied = api::VariedColumns(*spec, info);
  const std::int64_t total = spec->members();
  int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  jobs = static_cast<int>(std::clamp<std::int64_t>(jobs, 1, std::max<std::int64_t>(total, 1)));

  std::vector<api::StudyMemberRow> rows(static_cast<size_t>(total));
  std::atomic<std::int64_t> next{0};
  std::atomic<std::int64_t> done{0};
  std::atomic<std::int64_t> failed{0};
  std::mutex done_mutex;
  std::condition_variable all_done;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int w = 0; w < jobs; ++w) {
    workers.emplace_back([&] {
      for (std::int64_t i = next++; i < total; i = next++) {
        rows[static_cast<size_t>(i)] = RunMember(*spec, info, varied, i);
        if (rows[static_cast<size_t>(i)].status != "succeeded") ++failed;
        if (++done == total) {
          std::lock_guard<std::mutex> lock(done_mutex);
          all_done.notify_all();
        }
      }
    });
  }
  const bool tty = isatty(fileno(stderr)) != 0;
  std::int64_t last_line = -1;
  {
    // The progress line ten times a second; the wait ends as soon as the last member does.
    std::unique_lock<std::mutex> lock(done_mutex);
    while (done.load() < total) {
      lock.unlock();
      DrawProgress(done.load(), total, failed.load(), tty, last_line);
      lock.lock();
      all_done.wait_for(lock, std::chrono::milliseconds(100), [&] { return done.load() >= total; });
    }
  }
  for (auto& t : workers) t.join();
  DrawProgress(total, total, failed.load(), tty, last_line);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!options.csv_path.empty()) {
    std::ofstream csv(options.csv_path);
    const auto columns =
        api::MembersColumns(spec->scenario, varied, api::FigureNames(spec->scenario, rows));
    api::WriteMembersCsvHeader(
        csv,
        {"rollout study of " + spec->scenario + ": " + std::to_string(total) + " members" +
         (spec->label.empty() ? "" : ", label " + Json(spec->label).dump())},
        columns);
    for (const auto& r : rows) api::WriteMembersCsvRow(csv, r, columns);
    csv.close();
    if (!csv) {
      std::cerr << "rollout: writing '" << options.csv_path << "' failed\n";
      return 2;
    }
  }
  const Json summary = api::SummaryStatistics(spec->scenario, rows);
  if (options.json) {
    Json varied_json = Json::array();
    for (const auto& v : varied) varied_json.push_back({{"name", v.name}, {"unit", v.unit}});
    Json members = Json::array();
    for (const auto& r : rows) {
      members.push_back({{"member", r.member}, {"status", r.status}, {"varied", r.varied},
                         {"summary", r.summary}});
    }
    const Json out = {{"scenario", spec->scenario},
                      {"members", total},
                      {"counts", {{"succeeded", total - failed.load()}, {"failed", failed.load()}}},
                      {"wall_s", wall_s},
                      {"varied", varied_json},
                      {"summary", summary},
                      {"rows", members}};
    std::cout << out.dump() << "\n";
  } else {
    std::cerr << "rollout study: " << total << " members (" << failed.load() << " failed) in "
              << wall_s << " s on " << jobs << " threads\n";
    for (const auto& [name, s] : summary.items()) {
      std::cout << name << ": min " << s["min"].dump() << ", median " << s["median"].dump()
                << ", max " << s["max"].dump() << " " << s["unit"].get<std::string>() << "\n";
    }
  }
  return failed.load() == 0 ? 0 : 1;
}

}  // namespace rollout::cli
