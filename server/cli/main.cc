// rollout: run the built-in scenarios from the command line (API.md, Processes).
//   rollout list
//   rollout run SCENARIO [--set NAME=VALUE]... [--csv FILE] [--mcap FILE] [--arrow FILE] [--json]
//   rollout study SPEC.json [--csv members.csv] [--jobs N] [--json]   (cli/study_command.h)
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <string>
#include <utility>
#include <vector>

#include "rollout/api/arrow_stream_writer.h"
#include "rollout/api/codec.h"
#include "rollout/api/mcap_writer.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "server/cli/study_command.h"

namespace {

using rollout::core::ParamValue;

struct OutputFiles {
  std::ofstream csv, mcap, arrow;  // each open only if asked for
};

// Streams samples to the requested files as they come: CSV (header: channel names, first column
// t), MCAP and Arrow IPC stream (rollout/api/mcap_writer.h, arrow_stream_writer.h; their bytes
// are written out every 64 KiB so memory stays flat however long the run).
class FileSink : public rollout::core::Sink {
 public:
  FileSink(OutputFiles* files, std::vector<std::pair<std::string, std::string>> metadata,
           std::string topic)
      : files_(files), metadata_(std::move(metadata)), topic_(std::move(topic)) {}
  void OnStart(const rollout::core::RunLayout& layout) override {
    if (files_->csv.is_open()) rollout::api::WriteCsvHeader(files_->csv, layout.channels);
    if (files_->mcap.is_open()) {
      rollout::api::McapOptions options;
      options.topic = topic_;
      options.metadata = metadata_;
      mcap_.emplace(layout.channels, options);
      mcap_->Begin(mcap_bytes_);
    }
    if (files_->arrow.is_open()) {
      arrow_.emplace(layout.channels, rollout::api::ArrowOptions{metadata_, 65536});
      arrow_->Begin(arrow_bytes_);
    }
  }
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) override {
    const auto n = static_cast<size_t>(row.size());
    if (files_->csv.is_open()) rollout::api::WriteCsvRow(files_->csv, row.data(), n);
    if (mcap_) mcap_->AddRows(row.data(), 1, mcap_bytes_);
    if (arrow_) arrow_->AddRows(row.data(), 1, arrow_bytes_);
    Drain(64 * 1024);
    ++rows;
  }
  void OnEvent(const rollout::core::Event& e) override { events.push_back(e); }
  void OnFinish(const rollout::core::SimStatus& s, const rollout::core::Summary& sum) override {
    status = s;
    summary = sum;
    if (mcap_) mcap_->Finish(mcap_bytes_);
    if (arrow_) arrow_->Finish(arrow_bytes_);
    Drain(0);
  }
  long rows = 0;
  std::vector<rollout::core::Event> events;
  rollout::core::SimStatus status;
  rollout::core::Summary summary;

 private:
  void Drain(size_t threshold) {
    if (mcap_bytes_.size() > threshold) {
      files_->mcap.write(mcap_bytes_.data(), static_cast<std::streamsize>(mcap_bytes_.size()));
      mcap_bytes_.clear();
    }
    if (arrow_bytes_.size() > threshold) {
      files_->arrow.write(arrow_bytes_.data(), static_cast<std::streamsize>(arrow_bytes_.size()));
      arrow_bytes_.clear();
    }
  }
  OutputFiles* files_;
  std::vector<std::pair<std::string, std::string>> metadata_;
  std::string topic_;
  std::optional<rollout::api::McapWriter> mcap_;
  std::optional<rollout::api::ArrowStreamWriter> arrow_;
  std::string mcap_bytes_, arrow_bytes_;
};

int List() {
  for (const auto& s : rollout::core::Scenarios()) {
    std::cout << s.info.id << "\t" << s.info.title;
    if (!s.info.figures.empty()) std::cout << " (" << s.info.figures << ")";
    std::cout << "\n";
  }
  return 0;
}

int Fail(const std::string& message) {
  std::cerr << "rollout: " << message << "\n";
  return 2;
}

struct RunOutputs {
  std::string csv, mcap, arrow;
  bool json = false;
};

int Run(const std::string& id, const std::vector<std::string>& sets, const RunOutputs& outputs) {
  const rollout::core::Scenario* scenario = rollout::core::FindScenario(id);
  if (scenario == nullptr) {
    return Fail("unknown scenario '" + id + "' (see `rollout list`)");
  }
  std::map<std::string, ParamValue> overrides;
  for (const auto& kv : sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) return Fail("--set expects NAME=VALUE, got '" + kv + "'");
    const std::string name = kv.substr(0, eq);
    const rollout::core::ParamSpec* spec = scenario->info.FindParam(name);
    if (spec == nullptr) {
      std::string known;
      for (const auto& p : scenario->info.params) known += (known.empty() ? "" : ", ") + p.name;
      return Fail("parameter '" + name + "': unknown for " + id + " (known: " + known + ")");
    }
    auto value = rollout::api::ParamFromText(*spec, kv.substr(eq + 1));
    if (!value.ok()) return Fail("parameter '" + name + "': " + value.status().message());
    overrides[name] = *value;
  }
  rollout::core::ParamSet resolved;
  auto model = rollout::core::BuildScenario(id, overrides, &resolved);
  if (!model.ok()) {
    const auto& st = model.status();
    const rollout::core::ParamSpec* spec =
        scenario->info.FindParam(st.field().substr(0, st.field().find('/')));
    std::string msg = "parameter '" + st.field() + "': " + st.message();
    if (spec != nullptr && st.message().find(spec->BoundsText()) == std::string::npos &&
        spec->type != rollout::core::ParamType::kChoice) {
      msg += " (bounds " + spec->BoundsText() + ")";
    }
    return Fail(msg);
  }
  OutputFiles files;
  for (auto [path, file, mode] :
       {std::tuple{&outputs.csv, &files.csv, std::ios::out},
        std::tuple{&outputs.mcap, &files.mcap, std::ios::out | std::ios::binary},
        std::tuple{&outputs.arrow, &files.arrow, std::ios::out | std::ios::binary}}) {
    if (path->empty()) continue;
    file->open(*path, mode);
    if (!*file) return Fail("cannot write '" + *path + "'");
  }
  const std::vector<std::pair<std::string, std::string>> metadata = {
      {"rollout_version", ROLLOUT_VERSION},
      {"scenario", id},
      {"seed", std::to_string(model->seed)},
      {"params", rollout::api::ToJson(resolved).dump(-1, ' ', false,
                                                     rollout::api::Json::error_handler_t::replace)}};
  FileSink sink(&files, metadata, "/rollout/" + id);
  rollout::core::CancelToken token;
  const auto status = rollout::core::Simulate(*model, sink, &token);
  for (auto* file : {&files.csv, &files.mcap, &files.arrow}) {
    if (!file->is_open()) continue;
    file->close();
    if (!*file) return Fail("writing an output file failed (disk full?)");
  }
  if (outputs.json) {
    rollout::api::Json events = rollout::api::Json::array();
    for (const auto& e : sink.events) events.push_back(rollout::api::ToJson(e));
    rollout::api::Json out = {{"scenario", id},
                              {"params", rollout::api::ToJson(resolved)},
                              {"seed", model->seed},
                              {"status", rollout::api::ToJson(status)},
                              {"cpu_time_s", status.cpu_time_s},
                              {"summary", rollout::api::ToJson(sink.summary)},
                              {"samples", sink.rows},
                              {"events", events}};
    std::cout << out.dump() << "\n";
  } else {
    std::cerr << id << ": " << rollout::core::ToString(status.reason) << " at t = " << status.t
              << " s (" << status.message << "), " << sink.rows << " samples\n";
    for (const auto& [k, v] : sink.summary) std::cout << k << " = " << v << "\n";
  }
  return status.ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rollout: simulations of ball-plate manipulation and TBG trajectory generation"};
  app.require_subcommand(1);
  auto* list = app.add_subcommand("list", "list the scenarios with their titles");
  auto* run = app.add_subcommand("run", "run one scenario");
  std::string id;
  std::vector<std::string> sets;
  RunOutputs outputs;
  run->add_option("scenario", id, "scenario id (see `rollout list`)")->required();
  run->add_option("--set", sets, "override a parameter: NAME=VALUE (repeatable)");
  run->add_option("--csv", outputs.csv, "write every sample to this CSV file");
  run->add_option("--mcap", outputs.mcap,
                  "write every sample to this MCAP file (one JSON message per row; Foxglove opens it)");
  run->add_option("--arrow", outputs.arrow,
                  "write every sample to this Arrow IPC stream file (pandas, polars, pyarrow)");
  run->add_flag("--json", outputs.json, "print the run's summary as one JSON object on stdout");
  auto* study = app.add_subcommand(
      "study", "run a study (a sweep or Monte Carlo, the body of POST /api/studies) on all cores");
  rollout::cli::StudyCommandOptions study_options;
  study->add_option("spec", study_options.spec_path, "study spec JSON file")->required();
  study->add_option("--csv", study_options.csv_path,
                    "write the members table (pandas.read_csv(path, comment=\"#\"))");
  study->add_option("--jobs", study_options.jobs, "simulation threads (default: every core)")
      ->check(CLI::Range(1, 1024));
  study->add_option("--max-members", study_options.max_members,
                    "refuse a study of more members (default 100000)")
      ->check(CLI::Range(static_cast<std::int64_t>(1), static_cast<std::int64_t>(100'000'000)));
  study->add_flag("--json", study_options.json,
                  "print {scenario, members, counts, varied, summary, rows} as one JSON object");
  CLI11_PARSE(app, argc, argv);
  if (*list) return List();
  if (*study) return rollout::cli::RunStudyCommand(study_options);
  return Run(id, sets, outputs);
}
