#pragma once
// A server restarted on the same machine without --replica-id gets a new default id (host
// name:process id), so its previous life's claims would wait for their lease to run out. The
// replicas named "<this host>:<pid>" whose process is gone are known dead: their leases are
// ended at start-up, and the start-up sweep hands their runs back at once.
#include <string>

#include "server/store/run_claims.h"

namespace rollout::server {

// The ids of that form in `claims`' replicas whose process does not exist (kill(pid, 0) says
// ESRCH), other than `self`, expired; returns how many.
int ExpireDeadLocalReplicas(RunClaims& claims, const std::string& host, const std::string& self);

}  // namespace rollout::server
