#pragma once
// The oracles of the fuzz targets: besides what the sanitizers catch, a property that does not
// hold is a finding. FUZZ_CHECK prints the property and aborts, which libFuzzer records as a
// crash with the input that caused it.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "server/store/service_result.h"

#define FUZZ_CHECK(cond, what)                                                        \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      std::fprintf(stderr, "fuzz property failed: %s (%s:%d): %s\n", #cond, __FILE__, \
                   __LINE__, std::string(what).c_str());                              \
      std::abort();                                                                   \
    }                                                                                 \
  } while (0)

namespace rollout::fuzz {

// Every refusal of client input names the offending field (TEAM rules: a JSON pointer per bad
// field, RFC 6901: "" or a string starting with '/'), and is never an internal error.
inline void CheckClientError(const server::ServiceError& e) {
  FUZZ_CHECK(e.kind != server::ServiceError::Kind::kInternal, e.message);
  FUZZ_CHECK(!e.message.empty(), "an error without a message");
  if (e.kind == server::ServiceError::Kind::kInvalid) {
    FUZZ_CHECK(!e.errors.empty(), "an invalid-input error without a field: " + e.message);
    for (const auto& f : e.errors) {
      FUZZ_CHECK(f.pointer.empty() || f.pointer.front() == '/', "bad pointer " + f.pointer);
    }
  }
}

}  // namespace rollout::fuzz
