#pragma once
#include <atomic>
#include <optional>

// The signals a service gets: SIGTERM and SIGINT ask the main job to stop, SIGHUP to read
// its configuration again, SIGUSR1 to run the training phase again. The handlers only
// store to lock-free atomics; the frame loop and a camera's wait watch `interrupted()` and
// end, and the job asks why. The link's commands ask the same way (`ask`).
namespace sh::platform {

enum class SignalRequest { none, stop, reload, train };

// Installs the handlers. A second SIGINT ends the process at once (its default action),
// for a user whose job does not stop.
void catch_stop_signals();
// Set by SIGTERM, SIGINT, SIGHUP, SIGUSR1 or `ask`.
const std::atomic<bool>& interrupted();
// Asks as the signal would; safe from any thread.
void ask(SignalRequest request);
// The weightiest request: a stop, else a reload, else a training.
SignalRequest signal_request();

// What the job is to do when it starts again: both when both were asked.
struct Restart {
  bool reload = false, train = false;
};
// Before the job starts again: the reload and training asked, cleared; none after a stop,
// which stays.
std::optional<Restart> take_restart();

}  // namespace sh::platform
