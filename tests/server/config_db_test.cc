// --db, ROLLOUT_DB and --db-file: a URI is parsed as one (store/db_uri.h), a plain path is a
// SQLite file, and no message shows a password.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "server/app/config.h"
#include "server/store/db_uri.h"
#include "temp_dir.h"

namespace {

using rollout::server::DbUri;
using rollout::server::ParseDbUri;
using rollout::server::ServiceError;
using rollout::server::app::Config;
using rollout::server::app::ParseCommandLine;

// ParseCommandLine on `args` (after the program name): its return value and the config.
int ParseDbArgs(std::vector<std::string> args, Config& config) {
  std::vector<const char*> argv = {"rollout-server"};
  for (const auto& a : args) argv.push_back(a.c_str());
  return ParseCommandLine(static_cast<int>(argv.size()), argv.data(), config);
}

}  // namespace

TEST_CASE("config: a plain --db path is a SQLite file, even with colons in it", "[config][db]") {
  for (const std::string path : {"./data/rollout.db", "/var/lib/rollout.db", "postgresql:x.db",
                                 "a://b/../weird"}) {
    auto uri = ParseDbUri(path);
    if (path == "a://b/../weird") {
      // "a" is a valid scheme name: refused, not taken for a folder "a:".
      REQUIRE_FALSE(uri.ok());
      CHECK(uri.error().message.find("'a://'") != std::string::npos);
      continue;
    }
    REQUIRE(uri.ok());
    CHECK(uri->kind == DbUri::Kind::kSqlite);
    CHECK(uri->target == path);
    CHECK(uri->display == path);
  }
}

TEST_CASE("config: postgresql:// and postgres:// select PostgreSQL, any case", "[config][db]") {
  for (const std::string text :
       {"postgresql://rollout@db.example:5433/runs", "postgres://localhost/runs",
        "PostgreSQL:///runs?host=/tmp/pg", "postgresql://"}) {
    auto uri = ParseDbUri(text);
    REQUIRE(uri.ok());
    CHECK(uri->kind == DbUri::Kind::kPostgres);
    // libpq knows only the lower-case scheme.
    CHECK(uri->target == (text[0] == 'P' ? "postgresql:///runs?host=/tmp/pg" : text));
    CHECK(uri->display == text);  // no password: nothing hidden
    CHECK(uri->password.empty());
  }
}

TEST_CASE("config: an unknown --db scheme is refused with its name", "[config][db]") {
  for (const std::string scheme : {"mysql", "sqlite", "file", "http", "redis+tls"}) {
    auto uri = ParseDbUri(scheme + "://user:hunter2@host/db");
    REQUIRE_FALSE(uri.ok());
    CHECK(uri.error().kind == ServiceError::Kind::kInvalid);
    CHECK(uri.error().message ==
          "--db: unknown database URI scheme '" + scheme +
              "://' (postgresql:// or postgres:// for PostgreSQL, a plain file path for SQLite)");
  }
  Config config;
  CHECK(ParseDbArgs({"--db", "mysql://localhost/x"}, config) == 2);
}

TEST_CASE("config: the password of a URI is shown as *** and scrubbed from messages",
          "[config][db]") {
  auto in_authority = ParseDbUri("postgresql://alice:s%40cret@db.example/runs?sslmode=disable");
  REQUIRE(in_authority.ok());
  CHECK(in_authority->display == "postgresql://alice:***@db.example/runs?sslmode=disable");
  CHECK(in_authority->password == "s%40cret");
  CHECK(in_authority->Scrub("failed for s%40cret and s@cret") == "failed for *** and ***");

  auto in_query = ParseDbUri("postgres://db.example/runs?user=bob&password=pa55&sslmode=require");
  REQUIRE(in_query.ok());
  CHECK(in_query->display == "postgres://db.example/runs?user=bob&password=***&sslmode=require");

  // A malformed URI: libpq's reason, the URI without its password.
  auto broken = ParseDbUri("postgresql://alice:hunter2@[::1/runs");
  REQUIRE_FALSE(broken.ok());
  CHECK(broken.error().kind == ServiceError::Kind::kInvalid);
  CHECK(broken.error().message.find("--db: not a valid PostgreSQL URI") == 0);
  CHECK(broken.error().message.find("alice:***@") != std::string::npos);
  CHECK(broken.error().message.find("hunter2") == std::string::npos);

  auto bad_param = ParseDbUri("postgresql://alice:hunter2@host/runs?no_such_option=hunter2");
  REQUIRE_FALSE(bad_param.ok());
  CHECK(bad_param.error().message.find("no_such_option") != std::string::npos);
  CHECK(bad_param.error().message.find("hunter2") == std::string::npos);
}

TEST_CASE("config: ROLLOUT_DB is --db's variable, and --db wins over it", "[config][db]") {
  setenv("ROLLOUT_DB", "postgresql://from-env/runs", 1);
  Config from_env;
  CHECK(ParseDbArgs({}, from_env) == -1);
  CHECK(from_env.db == "postgresql://from-env/runs");
  Config from_cli;
  CHECK(ParseDbArgs({"--db", "/tmp/x.db"}, from_cli) == -1);
  CHECK(from_cli.db == "/tmp/x.db");
  unsetenv("ROLLOUT_DB");
  CHECK(Config{}.db == "./data/rollout.db");
}

TEST_CASE("config: --db-file reads the URI from a file, never printing it", "[config][db]") {
  rollout::test::TempDir dir;
  dir.Write("db-uri", "  postgresql://alice:hunter2@db.example/runs\n");
  Config config;
  CHECK(ParseDbArgs({"--db", "ignored.db", "--db-file", dir.file("db-uri")}, config) == -1);
  CHECK(config.db == "postgresql://alice:hunter2@db.example/runs");

  setenv("ROLLOUT_DB_FILE", dir.file("db-uri").c_str(), 1);
  Config from_env;
  CHECK(ParseDbArgs({}, from_env) == -1);
  CHECK(from_env.db == "postgresql://alice:hunter2@db.example/runs");
  unsetenv("ROLLOUT_DB_FILE");

  Config missing;
  missing.db_file = dir.file("absent");
  CHECK(rollout::server::app::ReadDbFile(missing) ==
        "--db-file " + dir.file("absent") + ": cannot read it (No such file or directory)");
  dir.Write("empty", " \n");
  Config empty;
  empty.db_file = dir.file("empty");
  CHECK(rollout::server::app::ReadDbFile(empty) == "--db-file " + dir.file("empty") +
                                                       ": the file is empty");
  dir.Write("two", "postgresql://a:hunter2@h/x\nsecond line\n");
  Config two;
  two.db_file = dir.file("two");
  const std::string problem = rollout::server::app::ReadDbFile(two);
  CHECK(problem == "--db-file " + dir.file("two") + ": the file must hold one line (the --db value)");

  dir.Write("bad", "mysql://alice:hunter2@h/x");
  Config bad;
  CHECK(ParseDbArgs({"--db-file", dir.file("bad")}, bad) == 2);
  bad.db = "mysql://alice:hunter2@h/x";
  bad.db_file = dir.file("bad");
  CHECK(rollout::server::app::OptionProblem(bad.Validate()).find("--db-file " + dir.file("bad") + ": unknown database URI scheme 'mysql://'") == 0);
}
