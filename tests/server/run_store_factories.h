#pragma once
// Every RunStore implementation the contract suite (store_contract_test.cc) runs against, each
// on a real database: SQLite in a file of a fresh temporary folder, PostgreSQL in a fresh
// database of the tests' real server (postgres_server.h; a server that cannot start throws, so
// the case fails and is never skipped). A new implementation adds its line here.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "domain_test_support.h"
#include "postgres_server.h"
#include "server/store/postgres_run_store.h"
#include "server/store/run_store.h"

namespace rollout::test {

struct RunStoreFactory {
  std::string name;
  // A new, empty store whose files (if any) live under `dir`.
  std::function<std::shared_ptr<server::RunStore>(const TempDir& dir)> open;
};

// A PostgresRunStore on a database of its own, dropped when the last reference to the store
// goes (after the store has closed its connections).
inline std::shared_ptr<server::RunStore> OpenPostgresOnTempDatabase() {
  struct Owned {
    TempDatabase database;  // destroyed after the store: members go in reverse order
    std::unique_ptr<server::PostgresRunStore> store;
  };
  auto owned = std::make_shared<Owned>();
  auto store = server::PostgresRunStore::Open(owned->database.uri());
  if (!store.ok()) throw std::runtime_error("PostgreSQL store: " + store.error().message);
  owned->store = std::move(store).value();
  return std::shared_ptr<server::RunStore>(owned, owned->store.get());
}

inline std::vector<RunStoreFactory> RunStoreFactories() {
  return {{"sqlite",
           [](const TempDir& dir) -> std::shared_ptr<server::RunStore> {
             return OpenStore(dir.file("contract.db"));
           }},
          {"postgresql", [](const TempDir&) { return OpenPostgresOnTempDatabase(); }}};
}

}  // namespace rollout::test
