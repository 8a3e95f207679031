#include "platform/stop_signals.hpp"

#include <csignal>

#include "core/error.hpp"

namespace sh::platform {
namespace {

std::atomic<bool> interrupted_{false};
std::atomic<SignalRequest> request_{SignalRequest::none};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<SignalRequest>::is_always_lock_free,
              "a signal handler may only touch lock-free atomics");

// The three signals are blocked while it runs (sa_mask): no handler interrupts another.
extern "C" void on_signal(int signal) {
  if (signal != SIGHUP)
    request_ = SignalRequest::stop;
  else if (request_ != SignalRequest::stop)
    request_ = SignalRequest::reload;
  interrupted_ = true;
}

void handle(int signal, int flags) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  action.sa_flags = flags;
  sigemptyset(&action.sa_mask);
  for (int blocked : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&action.sa_mask, blocked);
  if (sigaction(signal, &action, nullptr) != 0) throw Error("cannot handle signal " + std::to_string(signal));
}

}  // namespace

void catch_stop_signals() {
  handle(SIGTERM, SA_RESTART);
  handle(SIGHUP, SA_RESTART);
  handle(SIGINT, SA_RESTART | SA_RESETHAND);
}

const std::atomic<bool>& interrupted() {
  return interrupted_;
}

SignalRequest signal_request() {
  return request_;
}

void clear_reload_request() {
  SignalRequest reload = SignalRequest::reload;
  if (!request_.compare_exchange_strong(reload, SignalRequest::none)) return;
  interrupted_ = false;
  // A stop that came since the exchange must still end the next loop.
  if (request_ != SignalRequest::none) interrupted_ = true;
}

}  // namespace sh::platform
