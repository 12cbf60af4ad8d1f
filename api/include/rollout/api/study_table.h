#pragma once
// The members table of a study (GET /api/studies/{id}/members, `rollout study --csv`): one row per
// member with the columns member, run_id, status, then one per varied parameter
// (study_members.h, VariedColumns), then one per summary figure (named as in the run's summary,
// in the scenario's catalogue order, core/summary_figures.h). Shared by the server and the
// command line, so both write the same table.
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/api/study_members.h"

namespace rollout::api {

struct StudyTableColumn {
  std::string name;
  std::string unit;  // "" for member, run_id, status
};

struct StudyMemberRow {
  std::int64_t member = 0;
  std::string run_id;         // "" when not run through the server
  std::string status;         // a run status: queued, running, succeeded, failed, ...
  Json varied = Json::object();   // VariedValues
  Json summary = nullptr;     // the run's summary object (null until it finished)
};

// The figure names of a set of rows: those of the scenario's catalogue that some row reports,
// in catalogue order, then any other reported name in alphabetical order.
std::vector<std::string> FigureNames(const std::string& scenario,
                                     const std::vector<StudyMemberRow>& rows);

std::vector<StudyTableColumn> MembersColumns(const std::string& scenario,
                                             const std::vector<VariedColumn>& varied,
                                             const std::vector<std::string>& figures);

// {member, run_id, status, <varied>..., <figures>...}: missing values are null.
Json MemberRowJson(const StudyMemberRow& row, const std::vector<StudyTableColumn>& columns);

// Sorts by a column (numbers numerically, strings by bytes; null and missing values last in
// either order), ties by member index. False if `column` is not one of `columns`.
bool SortMemberRows(std::vector<StudyMemberRow>& rows, const std::vector<StudyTableColumn>& columns,
                    const std::string& column, bool descending);

// CSV for pandas.read_csv(path, comment="#"): `comments` as "# ..." lines first (a '#' can
// only start a line: values never contain one), a line "# units: name=unit, ...", then a header
// of column names and one line per row. Numbers in shortest round-trip form, null as an empty
// field.
void WriteMembersCsvHeader(std::ostream& out, const std::vector<std::string>& comments,
                           const std::vector<StudyTableColumn>& columns);
void WriteMembersCsvRow(std::ostream& out, const StudyMemberRow& row,
                        const std::vector<StudyTableColumn>& columns);

// Per figure over the SUCCEEDED members that report a finite value:
// {FIGURE: {min, median, max, count, unit, description}}; median of an even count is the mean of
// the two middle values.
Json SummaryStatistics(const std::string& scenario, const std::vector<StudyMemberRow>& rows);

}  // namespace rollout::api
