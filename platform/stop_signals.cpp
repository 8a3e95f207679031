#include "platform/stop_signals.hpp"

#include <csignal>

#include "core/error.hpp"

namespace sh::platform {
namespace {

constexpr unsigned kStop = 1, kReload = 2, kTrain = 4;

std::atomic<bool> interrupted_{false};
std::atomic<unsigned> requests_{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free,
              "a signal handler may only touch lock-free atomics");

unsigned bit_of(SignalRequest r) {
  switch (r) {
    case SignalRequest::stop: return kStop;
    case SignalRequest::reload: return kReload;
    case SignalRequest::train: return kTrain;
    case SignalRequest::none: break;
  }
  return 0;
}

// The signals are blocked while it runs (sa_mask): no handler interrupts another.
extern "C" void on_signal(int signal) {
  ask(signal == SIGHUP ? SignalRequest::reload : signal == SIGUSR1 ? SignalRequest::train : SignalRequest::stop);
}

void handle(int signal, int flags) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  action.sa_flags = flags;
  sigemptyset(&action.sa_mask);
  for (int blocked : {SIGTERM, SIGINT, SIGHUP, SIGUSR1}) sigaddset(&action.sa_mask, blocked);
  if (sigaction(signal, &action, nullptr) != 0) throw Error("cannot handle signal " + std::to_string(signal));
}

}  // namespace

void catch_stop_signals() {
  handle(SIGTERM, SA_RESTART);
  handle(SIGHUP, SA_RESTART);
  handle(SIGUSR1, SA_RESTART);
  handle(SIGINT, SA_RESTART | SA_RESETHAND);
}

const std::atomic<bool>& interrupted() {
  return interrupted_;
}

void ask(SignalRequest request) {
  requests_.fetch_or(bit_of(request));
  interrupted_ = true;
}

SignalRequest signal_request() {
  const unsigned r = requests_;
  return r & kStop     ? SignalRequest::stop
         : r & kReload ? SignalRequest::reload
         : r & kTrain  ? SignalRequest::train
                       : SignalRequest::none;
}

std::optional<Restart> take_restart() {
  const unsigned taken = requests_.fetch_and(kStop);
  if (taken & kStop || taken == 0) return std::nullopt;
  interrupted_ = false;
  // A stop or another request that came since the exchange must still end the next loop.
  if (requests_ != 0) interrupted_ = true;
  return Restart{(taken & kReload) != 0, (taken & kTrain) != 0};
}

}  // namespace sh::platform
