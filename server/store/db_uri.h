#pragma once
// Which database a --db value names, and how to show it without its password.
//
// Anything that starts like a URI ("scheme://", RFC 3986 section 3.1: a letter, then letters,
// digits, '+', '-' or '.') is parsed as one: postgresql:// and postgres:// are libpq connection
// URIs (PostgreSQL manual, section 34.1.1.2) and select the PostgreSQL store; any other scheme
// is refused, naming it. Everything else is a SQLite file path (the default store).
// No message made here or from a DbUri's text ever contains the password: it is replaced by
// "***" in `display`, and Scrub() removes it from a library's messages.
#include <string>
#include <string_view>

#include "server/store/service_result.h"

namespace rollout::server {

struct DbUri {
  enum class Kind { kSqlite, kPostgres };
  Kind kind = Kind::kSqlite;
  std::string target;    // the SQLite path, or the libpq URI as given (password included)
  std::string display;   // safe to print: the path, or the URI with its password as ***
  std::string password;  // the URI's password as written (empty if none), for Scrub()

  // `message` with every occurrence of the password (as written and percent-decoded) replaced
  // by ***.
  std::string Scrub(std::string message) const;
};

// kInvalid with a message naming the problem (an unknown scheme, a malformed URI) and never the
// password; `what` names the source in messages ("--db", "--db-file /run/secrets/db").
ServiceResult<DbUri> ParseDbUri(std::string_view text, std::string_view what = "--db");

}  // namespace rollout::server
