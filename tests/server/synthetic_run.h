#pragma once
// A stored run of no real scenario, for tests of the stream hub and its viewers: two channels
// (t, x), x settable, 100 Hz rows over 10 s.
#include <string>

#include "server/store/run_record.h"

namespace rollout::test {

inline rollout::server::RunRecord SyntheticRunRecord(const std::string& id,
                                                     const std::string& scenario) {
  rollout::server::RunRecord r;
  r.id = id;
  r.scenario = scenario;
  r.system = "test";
  r.created_ms = 1;
  r.layout.channels = {{"t", "s", "time"}, {"x", "m", "x"}};
  r.layout.settable_states = {"x"};
  r.layout.output_dt = 0.01;
  r.layout.t_end = 10.0;
  return r;
}

}  // namespace rollout::test
