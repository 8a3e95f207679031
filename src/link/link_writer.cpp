#include "link/link_writer.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace sh::link {

LinkWriter::LinkWriter(std::unique_ptr<platform::ByteSink> sink, LinkWriterConfig config)
    : sink_(std::move(sink)), config_(config), ring_(static_cast<std::size_t>(std::max(config.queue_frames, 1))) {
  thread_ = std::thread([this] { run(); });
}

LinkWriter::~LinkWriter() {
  flush(config_.write_timeout);
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void LinkWriter::push(const Frame& frame) {
  {
    std::lock_guard lock(mutex_);
    if (count_ == ring_.size()) {
      head_ = (head_ + 1) % ring_.size();
      --count_;
      dropped_.fetch_add(1);
    }
    Frame& slot = ring_[(head_ + count_) % ring_.size()];
    std::copy_n(frame.bytes.begin(), frame.size, slot.bytes.begin());
    slot.size = frame.size;
    ++count_;
  }
  changed_.notify_one();
}

bool LinkWriter::flush(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return count_ == 0 && !busy_; });
}

std::string LinkWriter::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

bool LinkWriter::pop(Frame& frame) {
  std::unique_lock lock(mutex_);
  busy_ = false;
  changed_.notify_all();
  changed_.wait(lock, [&] { return count_ > 0 || stopping_; });
  if (count_ == 0) return false;
  const Frame& slot = ring_[head_];
  std::copy_n(slot.bytes.begin(), slot.size, frame.bytes.begin());
  frame.size = slot.size;
  head_ = (head_ + 1) % ring_.size();
  --count_;
  busy_ = true;
  return true;
}

void LinkWriter::run() {
  Frame frame;
  while (pop(frame)) send(frame);
}

void LinkWriter::send(const Frame& frame) {
  while (true) {
    if (!sink_->is_open()) reopen();
    if (!sink_->is_open()) return;  // stopping
    static constexpr std::uint8_t delimiter[1] = {0};
    platform::WriteResult r = platform::WriteResult::written;
    if (cut_short_) r = sink_->write(delimiter, config_.write_timeout);
    if (r == platform::WriteResult::written) r = sink_->write(frame.wire(), config_.write_timeout);
    cut_short_ = r != platform::WriteResult::written;
    if (r == platform::WriteResult::written) return;
    if (r == platform::WriteResult::timed_out) {  // the device takes nothing: drop, go on
      dropped_.fetch_add(1);
      return;
    }
    sink_->close();
    failures_.fetch_add(1);
    std::lock_guard lock(mutex_);
    last_error_ = sink_->name() + ": write failed";
  }
}

// Tries until the device opens or the writer stops, waiting longer after each failure.
void LinkWriter::reopen() {
  while (true) {
    try {
      sink_->open();
      backoff_ = std::chrono::milliseconds{0};
      cut_short_ = true;
      reopened_ = ever_opened_;
      ever_opened_ = true;
      return;
    } catch (const Error& e) {
      std::unique_lock lock(mutex_);
      last_error_ = e.what();
      backoff_ = std::min(std::max(backoff_ * 2, config_.first_backoff), config_.max_backoff);
      if (changed_.wait_for(lock, backoff_, [&] { return stopping_; })) return;
    }
  }
}

}  // namespace sh::link
