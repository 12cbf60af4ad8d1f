#pragma once
// How a libpqxx failure reads as a ServiceError, for every PostgreSQL store: a lost or refused
// connection, a full disk, a busy server (SQLSTATE classes 08, 53, 57, 40; PostgreSQL manual,
// appendix A) are kUnavailable; a unique violation (23505) is kConflict; anything else is
// kInternal. No message keeps the URI's password.
#include <string>

#include "server/store/db_uri.h"
#include "server/store/service_result.h"

namespace rollout::server {

struct PostgresFailure {
  ServiceError error;
  // The database reported one of its own pages corrupt (data_corrupted, index_corrupted: XX001,
  // XX002): the store's Health() should say so.
  bool damaged = false;
};

// Call inside a catch block: classifies the exception being handled. `what` names the
// operation ("store: insert run r_...").
PostgresFailure CurrentPostgresFailure(const std::string& what, const DbUri& uri);

}  // namespace rollout::server
