#pragma once
// A run's final record is what its users see; after a failed batch (a full disk, an I/O error, a
// lost connection) it is also the next write. So a store's Update gets two more tries when the
// first fails with a passing failure (kUnavailable), 20 ms and then 40 ms later.
#include <chrono>
#include <thread>

#include "server/store/service_result.h"

namespace rollout::server {

template <class Call>
auto WithTransientRetries(Call&& call) -> decltype(call()) {
  auto result = call();
  for (int attempt = 1; attempt < 3 && !result.ok() &&
                        result.error().kind == ServiceError::Kind::kUnavailable;
       ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20 * attempt));
    result = call();
  }
  return result;
}

}  // namespace rollout::server
