#include "server/store/postgres_rows.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include <pqxx/pqxx>

#include "server/store/run_columns.h"

namespace rollout::server::pg {

// Shortest text that reads back as the same double (std::to_chars), in PostgreSQL's spelling of
// the non-finite values (float8in, manual 8.1.3).
std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// float8out's text (shortest exact with the default extra_float_digits = 1) back to the double.
double ReadDouble(const pqxx::field& f) {
  const char* b = f.c_str();
  const char* e = b + f.size();
  double v = 0.0;
  if (std::from_chars(b, e, v).ec != std::errc()) {
    throw std::runtime_error(std::string("not a number in column ") + f.name() + ": " + b);
  }
  return v;
}

std::optional<std::string> TextOrNull(const pqxx::field& f) {
  if (f.is_null()) return std::nullopt;
  return std::string(f.c_str(), f.size());
}

const char* NullOr(const std::optional<std::string>& s) { return s ? s->c_str() : nullptr; }

const char* NullIfEmpty(const std::string& s) { return s.empty() ? nullptr : s.c_str(); }

const char* const kRunColumns =
    "seq, id, scenario, system, params, seed, mode, speed, status, label, created_ms, "
    "started_ms, finished_ms, t, progress, num_samples, num_events, layout, summary, error, "
    "end_status, study_id, member_idx, keep_rows, owner";

RunRecord ReadRun(const pqxx::row& row) {
  RunRecord r;
  r.seq = row[0].as<std::int64_t>();
  r.id = row[1].as<std::string>();
  r.scenario = row[2].as<std::string>();
  r.system = row[3].as<std::string>();
  r.seed = static_cast<std::uint64_t>(row[5].as<std::int64_t>());
  r.mode = ParseRunMode(row[6].as<std::string>()).value_or(RunRecord{}.mode);
  r.speed = ReadDouble(row[7]);
  r.status = ParseRunStatus(row[8].as<std::string>()).value_or(RunStatus::kFailed);
  r.label = row[9].as<std::string>();
  r.created_ms = row[10].as<std::int64_t>();
  r.started_ms = row[11].as<std::int64_t>();
  r.finished_ms = row[12].as<std::int64_t>();
  r.t = ReadDouble(row[13]);
  r.progress = ReadDouble(row[14]);
  r.num_samples = row[15].as<std::int64_t>();
  r.num_events = row[16].as<std::int64_t>();
  ReadDocuments(r, TextOrNull(row[4]), TextOrNull(row[17]), TextOrNull(row[18]),
                TextOrNull(row[19]), TextOrNull(row[20]));
  if (!row[21].is_null()) {
    r.study = StudyMembership{row[21].as<std::string>(), row[22].as<std::int64_t>()};
  }
  r.keep_rows = row[23].as<std::int64_t>();
  if (!row[24].is_null()) r.owner = row[24].as<std::string>();
  return r;
}

}  // namespace rollout::server::pg
