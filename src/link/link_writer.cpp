#include "link/link_writer.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace sh::link {
namespace {

// How long a host's command may wait while no frame goes out.
constexpr std::chrono::milliseconds kReadEvery{20};
// Reads per call: a flood from the host cannot hold the frames up.
constexpr int kMaxReads = 4;

}  // namespace

LinkWriter::LinkWriter(std::unique_ptr<platform::ByteSink> sink, LinkWriterConfig config)
    : sink_(std::move(sink)),
      config_(config),
      ring_(static_cast<std::size_t>(std::max(config.queue_frames, 1))),
      captured_ns_(ring_.size()),
      latency_(config.measure_latency ? 10000 : 1),
      commands_taken_(config.commands_taken),
      commands_refused_(config.commands_refused) {
  thread_ = std::thread([this] { run(); });
}

LinkWriter::~LinkWriter() {
  if (!stalled_) flush(config_.write_timeout);
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void LinkWriter::push(const Frame& frame, std::int64_t captured_ns) {
  {
    std::lock_guard lock(mutex_);
    if (count_ == ring_.size()) drop_oldest();
    const std::size_t at = (head_ + count_) % ring_.size();
    Frame& slot = ring_[at];
    std::copy_n(frame.bytes.begin(), frame.size, slot.bytes.begin());
    slot.size = frame.size;
    captured_ns_[at] = captured_ns;
    ++count_;
  }
  wake_.notify_one();
}

void LinkWriter::drop_oldest() {
  head_ = (head_ + 1) % ring_.size();
  --count_;
  dropped_.fetch_add(1);
}

bool LinkWriter::flush(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  stalled_ = !drained_.wait_for(lock, timeout, [&] { return count_ == 0 && !busy_; });
  return !stalled_;
}

std::string LinkWriter::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

bool LinkWriter::pop(Frame& frame, std::int64_t& captured_ns) {
  std::unique_lock lock(mutex_);
  busy_ = false;
  drained_.notify_all();
  const auto ready = [&] { return count_ > 0 || stopping_; };
  while (!ready()) {
    if (!sink_->reads()) {
      wake_.wait(lock, ready);
    } else if (!wake_.wait_for(lock, kReadEvery, ready)) {
      lock.unlock();
      read_commands();
      lock.lock();
    }
  }
  if (stopping_) {  // what the flush before did not send is lost, and counted
    while (count_ > 0) drop_oldest();
    return false;
  }
  const Frame& slot = ring_[head_];
  std::copy_n(slot.bytes.begin(), slot.size, frame.bytes.begin());
  frame.size = slot.size;
  captured_ns = captured_ns_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  busy_ = true;
  return true;
}

void LinkWriter::run() {
  Frame frame;
  std::int64_t captured_ns = 0;
  while (pop(frame, captured_ns)) {
    send(frame, captured_ns);
    read_commands();
  }
}

void LinkWriter::read_commands() {
  if (!sink_->is_open()) return;
  const auto on_command = [&](CommandCode c) {
    if (c == CommandCode::status) status_asked_ = true;
    if (config_.on_command) config_.on_command(c);
  };
  for (int reads = 0; reads < kMaxReads; ++reads) {
    const std::size_t n = sink_->read(read_buffer_);
    if (n == 0) break;
    commands_.feed({read_buffer_.data(), n}, on_command);
  }
  commands_taken_ = config_.commands_taken + commands_.taken();
  commands_refused_ = config_.commands_refused + commands_.refused();
}

// steady_clock is CLOCK_MONOTONIC on Linux, the cameras' clock.
void LinkWriter::note_latency(std::int64_t captured_ns) {
  if (!config_.measure_latency || captured_ns <= 0) return;
  const auto now =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch());
  const std::int64_t us = (now.count() - captured_ns) / 1000;
  latency_.add(static_cast<std::uint32_t>(std::clamp<std::int64_t>(us, 0, UINT32_MAX)));
}

// One frame, through failures and reopens, until it is written, dropped or the writer stops.
void LinkWriter::send(const Frame& frame, std::int64_t captured_ns) {
  while (sink_->is_open() || open_sink()) {
    switch (write(frame)) {
      case platform::WriteResult::written:
        backoff_ = {};
        note_latency(captured_ns);
        return;
      case platform::WriteResult::dropped: dropped_.fetch_add(1); return;
      case platform::WriteResult::failed: break;
    }
    sink_->close();
    failures_.fetch_add(1);
    note_error(sink_->name() + ": write failed");
    if (!wait_backoff()) return;
  }
}

// After a reopen, or a frame cut short, the receiver may hold a partial frame: a
// delimiter first ends it.
platform::WriteResult LinkWriter::write(const Frame& frame) {
  static constexpr std::uint8_t delimiter[1] = {0};
  platform::WriteResult r = platform::WriteResult::written;
  if (needs_delimiter_) r = sink_->write(delimiter, config_.write_timeout);
  if (r == platform::WriteResult::written) r = sink_->write(frame.wire(), config_.write_timeout);
  needs_delimiter_ = r != platform::WriteResult::written;
  return r;
}

// Tries until the device opens (true) or the writer stops (false), backing off.
bool LinkWriter::open_sink() {
  while (true) {
    try {
      sink_->open();
      needs_delimiter_ = true;
      opened_ = true;
      return true;
    } catch (const Error& e) {
      note_error(e.what());
      if (!wait_backoff()) return false;
    }
  }
}

void LinkWriter::note_error(std::string error) {
  std::lock_guard lock(mutex_);
  last_error_ = std::move(error);
}

// Waits longer after each failure in a row; false when the writer is stopping.
bool LinkWriter::wait_backoff() {
  std::unique_lock lock(mutex_);
  backoff_ = std::min(std::max(backoff_ * 2, config_.first_backoff), config_.max_backoff);
  return !wake_.wait_for(lock, backoff_, [&] { return stopping_; });
}

}  // namespace sh::link
