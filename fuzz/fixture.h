#pragma once
// What the fuzz targets share: a real RunService over a real SQLite file in a temporary
// directory, holding one finished run whose samples the samples and HTTP targets read. Built once
// per fuzzing process (libFuzzer calls LLVMFuzzerTestOneInput millions of times in one process).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include "rollout/api/run_request.h"
#include "server/handlers/run_requests.h"
#include "server/jobs/run_service.h"
#include "server/store/sqlite_run_store.h"

namespace rollout::fuzz {

// Any problem setting up the fixture is a broken build, not a finding: say so and stop.
[[noreturn]] inline void FixtureFailed(const std::string& what) {
  std::fprintf(stderr, "fuzz fixture: %s\n", what.c_str());
  std::abort();
}

class ServiceFixture {
 public:
  explicit ServiceFixture(int workers = 1) {
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("rollout_fuzz_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(dir_);
    auto store = server::SqliteRunStore::Open((dir_ / "fuzz.db").string());
    if (!store.ok()) FixtureFailed(store.error().message);
    server::RunServiceOptions options;
    options.workers = workers;
    options.queue_capacity = 4;
    auto service =
        server::RunService::Create(std::shared_ptr<server::RunStore>(std::move(store).value()),
                                   options);
    if (!service.ok()) FixtureFailed(service.error().message);
    service_ = std::move(service).value();
    finished_id_ = SubmitAndWait(
        R"({"scenario":"unicycle.straight","duration":2,"label":"fuzz fixture"})");
  }
  ~ServiceFixture() {
    service_->Shutdown();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  server::RunService& service() { return *service_; }
  const std::string& finished_id() const { return finished_id_; }

  // Submits `request_json` and returns the id once the run is no longer queued.
  std::string Submit(const std::string& request_json) {
    std::vector<api::FieldError> errors;
    auto request = api::ParseRunRequest(api::Json::parse(request_json), errors);
    if (!request) FixtureFailed("fixture request refused: " + request_json);
    auto run = service_->Submit(server::handlers::ToSubmitRequest(std::move(*request)));
    if (!run.ok()) FixtureFailed("submit: " + run.error().message);
    return run->id;
  }

  std::string SubmitAndWait(const std::string& request_json) {
    const std::string id = Submit(request_json);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      auto got = service_->Get(id);
      if (got.ok() && server::IsFinished(got->status)) return id;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    FixtureFailed("the fixture run did not finish within 120 s");
  }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<server::RunService> service_;
  std::string finished_id_;
};

}  // namespace rollout::fuzz
