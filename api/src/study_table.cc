#include "rollout/api/study_table.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "rollout/core/summary_figures.h"

namespace rollout::api {
namespace {

Json CellValue(const StudyMemberRow& row, const std::string& name) {
  if (name == "member") return row.member;
  if (name == "run_id") return row.run_id;
  if (name == "status") return row.status;
  if (auto it = row.varied.find(name); it != row.varied.end()) return *it;
  if (row.summary.is_object()) {
    if (auto it = row.summary.find(name); it != row.summary.end()) return *it;
  }
  return nullptr;
}

std::string CsvField(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_number_float()) {
    const double d = v.get<double>();
    return std::isfinite(d) ? FormatDouble(d) : "";
  }
  if (v.is_number()) return v.dump();
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

}  // namespace

std::vector<std::string> FigureNames(const std::string& scenario,
                                     const std::vector<StudyMemberRow>& rows) {
  std::set<std::string> reported;
  for (const auto& r : rows) {
    if (!r.summary.is_object()) continue;
    for (const auto& [k, v] : r.summary.items()) reported.insert(k);
  }
  std::vector<std::string> out;
  for (const auto& f : core::SummaryFigures(scenario)) {
    if (reported.erase(f.name) != 0) out.push_back(f.name);
  }
  out.insert(out.end(), reported.begin(), reported.end());
  return out;
}

std::vector<StudyTableColumn> MembersColumns(const std::string& scenario,
                                             const std::vector<VariedColumn>& varied,
                                             const std::vector<std::string>& figures) {
  std::vector<StudyTableColumn> cols = {{"member", ""}, {"run_id", ""}, {"status", ""}};
  for (const auto& v : varied) cols.push_back({v.name, v.unit});
  for (const auto& f : figures) {
    cols.push_back({f, core::DescribeSummaryFigure(scenario, f).unit});
  }
  return cols;
}

Json MemberRowJson(const StudyMemberRow& row, const std::vector<StudyTableColumn>& columns) {
  Json out = Json::object();
  for (const auto& c : columns) out[c.name] = CellValue(row, c.name);
  return out;
}

bool SortMemberRows(std::vector<StudyMemberRow>& rows, const std::vector<StudyTableColumn>& columns,
                    const std::string& column, bool descending) {
  if (std::none_of(columns.begin(), columns.end(),
                   [&](const StudyTableColumn& c) { return c.name == column; })) {
    return false;
  }
  struct Keyed {
    Json key;
    std::size_t at;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) keyed.push_back({CellValue(rows[i], column), i});
  auto missing = [](const Json& v) {
    return v.is_null() || (v.is_number_float() && !std::isfinite(v.get<double>()));
  };
  std::stable_sort(keyed.begin(), keyed.end(), [&](const Keyed& a, const Keyed& b) {
    const bool ma = missing(a.key), mb = missing(b.key);
    if (ma != mb) return mb;  // present values first, in either order
    if (ma) return rows[a.at].member < rows[b.at].member;
    if (a.key == b.key) return rows[a.at].member < rows[b.at].member;
    bool less;
    if (a.key.is_number() && b.key.is_number()) {
      less = a.key.get<double>() < b.key.get<double>();
    } else if (a.key.is_number() != b.key.is_number()) {
      less = a.key.is_number();  // numbers before strings
    } else {
      less = a.key < b.key;
    }
    return descending ? !less : less;
  });
  std::vector<StudyMemberRow> sorted;
  sorted.reserve(rows.size());
  for (const auto& k : keyed) sorted.push_back(std::move(rows[k.at]));
  rows = std::move(sorted);
  return true;
}

void WriteMembersCsvHeader(std::ostream& out, const std::vector<std::string>& comments,
                           const std::vector<StudyTableColumn>& columns) {
  for (const auto& c : comments) out << "# " << c << '\n';
  out << "# units:";
  bool first = true;
  for (const auto& c : columns) {
    if (c.unit.empty()) continue;
    out << (first ? " " : ", ") << c.name << "=" << c.unit;
    first = false;
  }
  out << '\n';
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i].name;
  out << '\n';
}

void WriteMembersCsvRow(std::ostream& out, const StudyMemberRow& row,
                        const std::vector<StudyTableColumn>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) line += ',';
    line += CsvField(CellValue(row, columns[i].name));
  }
  line += '\n';
  out << line;
}

Json SummaryStatistics(const std::string& scenario, const std::vector<StudyMemberRow>& rows) {
  Json out = Json::object();
  for (const auto& name : FigureNames(scenario, rows)) {
    std::vector<double> values;
    for (const auto& r : rows) {
      if (r.status != "succeeded" || !r.summary.is_object()) continue;
      auto it = r.summary.find(name);
      if (it == r.summary.end() || !it->is_number()) continue;
      const double v = it->get<double>();
      if (std::isfinite(v)) values.push_back(v);
    }
    const core::SummaryFigure f = core::DescribeSummaryFigure(scenario, name);
    Json s = {{"count", values.size()}, {"unit", f.unit}, {"description", f.description}};
    if (values.empty()) {
      s["min"] = s["median"] = s["max"] = nullptr;
    } else {
      std::sort(values.begin(), values.end());
      const std::size_t n = values.size();
      s["min"] = values.front();
      s["max"] = values.back();
      s["median"] = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    }
    out[name] = s;
  }
  return out;
}

}  // namespace rollout::api
