// libFuzzer target: a WebSocket client message on /api/runs/{id}/stream, through
// handlers::ParseLiveCommand and RunService::Control against a real live run (the handler's
// whole path: JSON parse, type dispatch, pace/pause/resume/disturb/cancel on the run's control). The run is kept paused
// and slow so that most inputs reach a live run; when an input cancels or finishes it, the next
// input gets a fresh one. Properties: a refusal names a field with a JSON pointer and is never
// an internal error; an accepted pace leaves the run at a speed in (0, max_speed].
#include <cstddef>
#include <cstdint>
#include <string>

#include "check.h"
#include "fixture.h"

namespace {

rollout::fuzz::ServiceFixture& Fixture() {
  static auto* fixture = new rollout::fuzz::ServiceFixture();  // lives until exit
  return *fixture;
}

// A queued-or-running live run, paused, at a speed that keeps it alive for hours of wall time.
const std::string& LiveRun() {
  static std::string id;
  auto& fx = Fixture();
  if (!id.empty()) {
    auto run = fx.service().Get(id);
    if (run.ok() && !rollout::server::IsFinished(run->status)) return id;
  }
  id = fx.Submit(R"({"scenario":"ball_plate.position","mode":"live","speed":0.001,"duration":100})");
  auto paused = fx.service().Pause(id);
  if (!paused.ok()) rollout::fuzz::FixtureFailed("pause: " + paused.error().message);
  return id;
}

}  // namespace

// The fixture (a finished run, for the ws target a live one) is made before the first input, so
// its set-up time does not count against libFuzzer's per-input timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)LiveRun();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rollout;
  const std::string& id = LiveRun();
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto command = server::handlers::ParseLiveCommand(text);
  auto state = command.ok() ? Fixture().service().Control(id, *command)
                            : server::ServiceResult<server::LiveState>(command.error());
  if (!state.ok()) {
    // A finished run (an earlier input cancelled it, or a resume at high speed ran it out) is a
    // conflict, which is a valid answer, not a finding.
    fuzz::CheckClientError(state.error());
    return 0;
  }
  const double max_speed = Fixture().service().options().max_speed;
  FUZZ_CHECK(state->speed > 0 && state->speed <= max_speed,
             "live speed out of bounds: " + std::to_string(state->speed));
  // Keep the run paused and slow for the next input (an accepted resume/pace would let it run).
  if (!state->paused || state->speed > 0.001) {
    (void)Fixture().service().Pause(id);
    (void)Fixture().service().Pace(id, 0.001);
  }
  return 0;
}
