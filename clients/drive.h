#pragma once
// drcmpc-client drive: one closed-loop episode of a scenario with the ego's plans requested from
// a running drcmpc-service (HTTP or DDS) each step. The world is the simulator's (core/sim):
// the obstacles move exactly as in `drcmpc simulate`, their MPCs solved locally; only the ego's
// plan comes from the service, through EgoPolicy::plan_source. The episode log
// (drcmpc-episode/1, docs/episode-log.md) is written atomically at the end, and only then.
// docs/service.md, "drcmpc-client drive".
#include "clients/client_args.h"

namespace drcmpc::clients {

// The exit status: 0 the episode ran (whatever the plans' statuses), 2 bad options or a request
// the service refused (HTTP 4xx, DDS "invalid"), 3 the service did not answer, stayed busy or
// failed.
int driveCommand(const Args& a);

}  // namespace drcmpc::clients
