#include "rollout/core/summary_figures.h"

#include <map>
#include <memory>
#include <utility>

#include "rollout/core/scenario.h"

namespace rollout::core {
namespace {

struct NamedFigure {
  const char* name;
  const char* unit;  // nullptr: the unit of the channel named `channel`
  const char* channel;
  const char* description;
};

// Figures of each system's own summarizer (core/src/<system>/*summar*.cc), with the conditional
// ones (reported only when the event that sets them happened) marked.
struct SystemFigures {
  std::vector<NamedFigure> figures;
  std::vector<std::string> conditional;  // appended to the default run's list when missing
};

const SystemFigures& FiguresOf(const std::string& system) {
  static const std::map<std::string, SystemFigures> table = {
      {"unicycle",
       {{{"arrival_error", "m", nullptr, "distance r to the target at t_f (eq. 57)"},
         {"heading_error", "rad", nullptr, "|theta| wrapped to (-pi, pi] at t_f"},
         {"a_arc_at_t_f", "m", nullptr, "arc length a_arc to the target at t_f (section 5.4)"},
         {"peak_v_signed", "m/s", nullptr, "the speed v of largest magnitude, with its sign"},
         {"terminal_hold_t", "s", nullptr,
          "time the TBG law entered the terminal hold (xi = xi_sw, section 2.5)"},
         {"v_sign_changes", "1", nullptr, "number of sign changes of the speed v (reversals)"}},
        {"arrival_error", "heading_error", "a_arc_at_t_f", "terminal_hold_t"}}},
      {"arm",
       {{{"arrival_error", "m", nullptr, "end-effector distance to the target at t_f"},
         {"t_sw", "s", nullptr, "time the TBG law entered the terminal hold"},
         {"initial_Q2", nullptr, "Q2", "null-space subtask Q2 at t = 0"},
         {"initial_Q3", nullptr, "Q3", "null-space subtask Q3 at t = 0"},
         {"min_Q3", nullptr, "Q3", "smallest Q3 over the run"},
         {"max_Q3", nullptr, "Q3", "largest Q3 over the run"},
         {"max_qdot_after_t_f", "rad/s", nullptr,
          "largest joint-rate norm |qdot| from t_f on (the hold keeps the arm still)"}},
        {"arrival_error", "t_sw", "initial_Q2", "initial_Q3", "min_Q3", "max_Q3",
         "max_qdot_after_t_f"}}},
      {"ball_plate",
       {{{"final_max_abs_bp", "m", nullptr, "largest of |xb|, |yb|, |xp|, |yp| at the end"},
         {"stop_reason", "1", nullptr,
          "why the supervisor stopped: 0 = it did not, 1 = converged, 2 = cycle limit"},
         {"time_scale_switchings", "1", nullptr,
          "time-scale reversals plus the final stop (section 9)"}},
        {}}},
  };
  static const SystemFigures none;
  auto it = table.find(system);
  return it == table.end() ? none : it->second;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

const ChannelInfo* FindChannel(const std::vector<ChannelInfo>& channels, const std::string& name) {
  for (const auto& c : channels) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

SummaryFigure Describe(const std::string& system, const std::vector<ChannelInfo>& channels,
                       const std::string& name) {
  for (const auto& f : FiguresOf(system).figures) {
    if (name != f.name) continue;
    std::string unit = f.unit != nullptr ? f.unit : "";
    if (f.channel != nullptr) {
      if (const ChannelInfo* c = FindChannel(channels, f.channel)) unit = c->unit;
    }
    return {name, unit, f.description};
  }
  // The StandardSummarizer's patterns (core/summary.h).
  if (name == "end_t") return {name, "s", "simulated time at which the run ended"};
  if (EndsWith(name, "_count")) {
    const std::string type = name.substr(0, name.size() - 6);
    return {name, "1", "number of '" + type + "' events"};
  }
  if (name.rfind("peak_", 0) == 0) {
    std::string channel = name.substr(5);
    if (EndsWith(channel, "_t")) {
      const std::string base = channel.substr(0, channel.size() - 2);
      if (FindChannel(channels, base) != nullptr) {
        return {name, "s", "time of the peak |" + base + "|"};
      }
    }
    if (const ChannelInfo* c = FindChannel(channels, channel)) {
      return {name, c->unit, "peak |" + channel + "| (" + c->description + ")"};
    }
  }
  if (name.rfind("final_", 0) == 0) {
    const std::string channel = name.substr(6);
    if (const ChannelInfo* c = FindChannel(channels, channel)) {
      return {name, c->unit, channel + " at the end of the run (" + c->description + ")"};
    }
  }
  return {name, "", ""};
}

struct Catalogue {
  std::string system;
  std::vector<ChannelInfo> channels;
  std::vector<SummaryFigure> figures;
};

// The default model of each scenario gives its channels; its summarizer, finished before any
// sample, gives the names every run reports (the conditional ones are added from the table).
std::map<std::string, Catalogue, std::less<>> BuildCatalogues() {
  std::map<std::string, Catalogue, std::less<>> out;
  for (const Scenario& s : Scenarios()) {
    Catalogue cat;
    cat.system = s.info.system;
    std::vector<std::string> names;
    Result<SimulationModel> model = BuildScenario(s.info.id, {});
    if (model.ok()) {
      cat.channels = model->controller().channels();
      std::unique_ptr<Summarizer> summarizer = model->controller().MakeSummarizer();
      for (const auto& [name, value] : summarizer->Finish(0.0)) names.push_back(name);
    }
    for (const auto& name : FiguresOf(cat.system).conditional) {
      bool present = false;
      for (const auto& n : names) present = present || n == name;
      if (!present) names.push_back(name);
    }
    for (const auto& name : names) cat.figures.push_back(Describe(cat.system, cat.channels, name));
    out.emplace(s.info.id, std::move(cat));
  }
  return out;
}

const std::map<std::string, Catalogue, std::less<>>& Catalogues() {
  static const auto catalogues = BuildCatalogues();
  return catalogues;
}

}  // namespace

const std::vector<SummaryFigure>& SummaryFigures(std::string_view scenario_id) {
  static const std::vector<SummaryFigure> none;
  auto it = Catalogues().find(scenario_id);
  return it == Catalogues().end() ? none : it->second.figures;
}

SummaryFigure DescribeSummaryFigure(std::string_view scenario_id, const std::string& name) {
  auto it = Catalogues().find(scenario_id);
  if (it == Catalogues().end()) return {name, "", ""};
  for (const auto& f : it->second.figures) {
    if (f.name == name) return f;
  }
  return Describe(it->second.system, it->second.channels, name);
}

}  // namespace rollout::core
