#pragma once
// Every RunStore implementation the contract suite (store_contract_test.cc) runs against, each
// on a real database in a fresh temporary folder. A new implementation adds its line here.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "domain_test_support.h"
#include "server/store/run_store.h"

namespace rollout::test {

struct RunStoreFactory {
  std::string name;
  // A new, empty store whose files (if any) live under `dir`.
  std::function<std::shared_ptr<server::RunStore>(const TempDir& dir)> open;
};

inline std::vector<RunStoreFactory> RunStoreFactories() {
  return {{"sqlite", [](const TempDir& dir) -> std::shared_ptr<server::RunStore> {
             return OpenStore(dir.file("contract.db"));
           }}};
}

}  // namespace rollout::test
