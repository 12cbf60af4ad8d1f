#pragma once
// The WebSocket message shapes (API.md WebSocket), built once per publish and shared by every
// subscriber. Numbers are written in shortest round-trip form (api::FormatDouble), so a frame
// row parsed by the browser equals the stored sample bit for bit.
//   {"type":"meta","run":{...},"channels":[{name,unit,description}],"output_dt":s,
//    "t_end":s,"settable_states":[...]}
//   {"type":"frames","first_index":k,"rows":[[t,x1,...],...]}        rows k, k+1, ...
//   {"type":"event","index":i,"event":{t,type,detail,values}}
//   {"type":"status","status":"running","progress":0.42,"t":1.3,"paused":false,"speed":1}
//   {"type":"end","status":"succeeded","summary":{...},"end":{reason,t,message},"error":null}
//   {"type":"dropped","reason":"..."}                                  last message, then close
//   {"type":"run","run":{...}}            /api/stream: on every status change of any run
//   {"type":"deleted","id":"r_..."}       /api/stream: a run was deleted
#include <cstdint>
#include <string>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"
#include "server/stream/subscription.h"

namespace rollout::server {

struct LiveState {
  RunStatus status = RunStatus::kQueued;
  double t = 0.0;
  double progress = 0.0;
  bool paused = false;
  double speed = 1.0;
};

Message MakeMeta(const RunRecord& run);
Message MakeFrames(std::int64_t first_index, int width, const double* values, std::int64_t rows);
Message MakeEvent(std::int64_t index, const core::Event& event);
Message MakeStatus(const LiveState& state);
Message MakeEnd(const RunRecord& run);  // from a finished record
Message MakeDropped(const std::string& reason);
Message MakeRunChanged(const RunRecord& run);
Message MakeRunDeleted(const std::string& id);

}  // namespace rollout::server
