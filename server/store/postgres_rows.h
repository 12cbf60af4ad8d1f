#pragma once
// The PostgreSQL stores' shared spelling of values and of a `runs` row: the run store
// (postgres_run_store.cc) and the replicas' claims (postgres_run_claims.cc) read runs alike.
#include <optional>
#include <string>

#include <pqxx/row>

#include "server/store/run_record.h"

namespace rollout::server::pg {

// Shortest text that reads back as the same double (std::to_chars), in PostgreSQL's spelling of
// the non-finite values (float8in, manual 8.1.3).
std::string Num(double v);
// float8out's text (shortest exact with the default extra_float_digits = 1) back to the double.
double ReadDouble(const pqxx::field& f);
std::optional<std::string> TextOrNull(const pqxx::field& f);
const char* NullOr(const std::optional<std::string>& s);
const char* NullIfEmpty(const std::string& s);

// The columns ReadRun reads, in its order (for SELECT and RETURNING).
extern const char* const kRunColumns;
RunRecord ReadRun(const pqxx::row& row);

}  // namespace rollout::server::pg
