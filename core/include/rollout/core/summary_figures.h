#pragma once
// The figures of merit a scenario's runs report in their summary, with a unit and a description,
// so tables, heat maps and axes can label them (like parameters and channels). A run's summary
// is a list of (name, value) pairs made by its controller's Summarizer; the names follow the
// StandardSummarizer's patterns (end_t, <event>_count, peak_<channel>, peak_<channel>_t,
// final_<channel>) plus each system's own figures.
#include <string>
#include <string_view>
#include <vector>

namespace rollout::core {

struct SummaryFigure {
  std::string name;         // as in the run's summary, e.g. "arrival_error"
  std::string unit;         // SI unit, "1" for counts and dimensionless figures
  std::string description;
};

// Every figure a run of this scenario can report, in the order a run reports them; figures a
// run reports only in some cases (e.g. "arrival_error" once t_f was reached) are included.
// Empty for an unknown scenario id. Computed once per process (the default model's channels).
const std::vector<SummaryFigure>& SummaryFigures(std::string_view scenario_id);

// The unit and description of one figure name of a scenario; a name the catalogue does not know
// gets unit "" and an empty description.
SummaryFigure DescribeSummaryFigure(std::string_view scenario_id, const std::string& name);

}  // namespace rollout::core
