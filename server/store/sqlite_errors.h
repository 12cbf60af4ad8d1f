#pragma once
// The one classification of SQLite's primary result codes that every SQLite-backed store uses:
// what waiting or freeing space can fix (busy, locked, full, read-only, I/O, cannot open,
// permission, out of memory) is a passing failure (ServiceError::kUnavailable); anything else, a
// damaged file among them, is internal.
#include <sqlite3.h>

namespace rollout::server {

inline bool IsPassingSqliteError(int extended_code) {
  switch (extended_code & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_FULL:
    case SQLITE_READONLY:
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
      return true;
    default:
      return false;
  }
}

}  // namespace rollout::server
