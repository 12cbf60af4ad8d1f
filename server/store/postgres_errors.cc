#include "server/store/postgres_errors.h"

#include <pqxx/pqxx>

#include <exception>

namespace rollout::server {
namespace {

bool TransientPgState(const std::string& sqlstate) {
  const std::string c = sqlstate.substr(0, 2);
  return c == "08" || c == "53" || c == "57" || c == "40";
}

}  // namespace

PostgresFailure CurrentPostgresFailure(const std::string& what, const DbUri& uri) {
  try {
    throw;
  } catch (const pqxx::broken_connection& e) {
    return {ServiceError::Unavailable(uri.Scrub(std::string(e.what()) + " (" + what + ")"))};
  } catch (const pqxx::in_doubt_error& e) {
    return {ServiceError::Unavailable(uri.Scrub(std::string(e.what()) + " (" + what + ")"))};
  } catch (const pqxx::sql_error& e) {
    std::string msg = uri.Scrub(std::string(e.what()) + " (" + what + ")");
    if (e.sqlstate() == "23505") return {ServiceError::Conflict(std::move(msg))};
    if (e.sqlstate() == "XX001" || e.sqlstate() == "XX002") {
      return {ServiceError::Internal(std::move(msg)), true};
    }
    if (TransientPgState(e.sqlstate())) return {ServiceError::Unavailable(std::move(msg))};
    return {ServiceError::Internal(std::move(msg))};
  } catch (const std::exception& e) {
    return {ServiceError::Internal(uri.Scrub(what + ": " + e.what()))};
  } catch (...) {
    return {ServiceError::Internal(what + ": an unknown exception")};
  }
}

}  // namespace rollout::server
