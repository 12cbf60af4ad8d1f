#pragma once
// A run store and the study store beside it, on one real database, for every implementation the
// study store contract suite (study_store_contract_test.cc) runs against: a SQLite file of a
// fresh temporary folder, and a fresh database of the tests' real PostgreSQL server. A server
// that cannot start throws, so the case fails and is never skipped.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "run_store_factories.h"
#include "server/studies/postgres_study_store.h"
#include "server/studies/sqlite_study_store.h"

namespace rollout::test {

struct StudyStores {
  std::shared_ptr<server::RunStore> runs;
  std::shared_ptr<server::StudyStore> studies;
};

struct StudyStoreFactory {
  std::string name;
  std::function<StudyStores(const TempDir& dir)> open;
};

inline std::vector<StudyStoreFactory> StudyStoreFactories() {
  return {{"sqlite",
           [](const TempDir& dir) {
             const std::string path = dir.file("studies.db");
             StudyStores s;
             s.runs = OpenStore(path);
             auto studies = server::SqliteStudyStore::Open(path);
             if (!studies.ok()) throw std::runtime_error("SQLite study store: " + studies.error().message);
             s.studies = std::move(studies).value();
             return s;
           }},
          {"postgresql", [](const TempDir&) {
             struct Owned {
               TempDatabase database;  // destroyed after both stores
               std::unique_ptr<server::PostgresRunStore> runs;
               std::unique_ptr<server::PostgresStudyStore> studies;
             };
             auto owned = std::make_shared<Owned>();
             auto runs = server::PostgresRunStore::Open(owned->database.uri());
             if (!runs.ok()) throw std::runtime_error("PostgreSQL store: " + runs.error().message);
             owned->runs = std::move(runs).value();
             auto studies = server::PostgresStudyStore::Open(owned->database.uri());
             if (!studies.ok()) throw std::runtime_error("PostgreSQL study store: " + studies.error().message);
             owned->studies = std::move(studies).value();
             return StudyStores{std::shared_ptr<server::RunStore>(owned, owned->runs.get()),
                                std::shared_ptr<server::StudyStore>(owned, owned->studies.get())};
           }}};
}

}  // namespace rollout::test
