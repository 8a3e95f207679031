#pragma once
#include <atomic>

// The signals a service gets: SIGTERM and SIGINT ask the main job to stop, SIGHUP to read
// its configuration again. The handlers only store to lock-free atomics; the frame loop
// and a camera's wait watch `interrupted()` and end, and the job asks why.
namespace sh::platform {

enum class SignalRequest { none, stop, reload };

// Installs the handlers. A second SIGINT ends the process at once (its default action),
// for a user whose job does not stop.
void catch_stop_signals();
// Set by SIGTERM, SIGINT or SIGHUP.
const std::atomic<bool>& interrupted();
// A stop outranks a reload asked before or after it.
SignalRequest signal_request();
// Before the job starts again after a reload; a stop asked meanwhile stays.
void clear_reload_request();

}  // namespace sh::platform
