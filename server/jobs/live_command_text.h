#pragma once
// A live command as one line of text, for a replica to pass it to the replica that executes the
// run (store/run_notices.h): "pace 2", "pause", "resume", "cancel", "disturb x=8 y=-0.5".
// Numbers are written shortest round-trip, so the command applied there is the one sent.
#include <optional>
#include <string>
#include <string_view>

#include "server/jobs/run_service.h"

namespace rollout::server {

std::string FormatLiveCommand(const LiveCommand& command);
std::optional<LiveCommand> ParseLiveCommandText(std::string_view text);

}  // namespace rollout::server
