#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/buffer_list.hpp"
#include "link/command_reader.hpp"
#include "link/link_latency.hpp"
#include "link/protocol.hpp"
#include "platform/byte_link.hpp"

namespace sh::link {

struct LinkWriterConfig {
  int queue_frames = 32;  // about a second of poses: older ones are of no use to a receiver
  std::chrono::milliseconds write_timeout{500};
  std::chrono::milliseconds first_backoff{50}, max_backoff{2000};
  // Record each frame's latency from its capture (a CLOCK_MONOTONIC timestamp, as cameras
  // stamp them) to its last byte handed to the device.
  bool measure_latency = false;
  // Each command the host sends back (a sink that reads: serial, UDP), called on the
  // writer's thread.
  std::function<void(CommandCode)> on_command{};
  // Commands counted before this writer (by the one of the job's last start).
  std::uint32_t commands_taken = 0, commands_refused = 0;
};

// Sends frames to a ByteSink from its own thread, so that the frame loop never waits on
// the link. push() copies the frame into a fixed ring; when the ring is full (the link is
// slower than the poses, or gone) the oldest frame is dropped and counted. When the device
// fails (cable out, port closed, EIO) the thread closes it and opens it again with a
// doubling back-off, and everything else goes on. A sink that reads has what came back
// read by the same thread, after each frame and every 20 ms while idle, into a fixed
// buffer: the host's commands.
class LinkWriter {
 public:
  explicit LinkWriter(std::unique_ptr<platform::ByteSink> sink, LinkWriterConfig config = {});
  // Sends what is queued for one write timeout, unless the last flush() timed out, then
  // stops (within the write in progress).
  ~LinkWriter();
  LinkWriter(const LinkWriter&) = delete;
  LinkWriter& operator=(const LinkWriter&) = delete;

  // `captured_ns`: the capture time of the frame's camera frame, 0 for none.
  void push(const Frame& frame, std::int64_t captured_ns = 0);
  // Waits until the queue is empty or `timeout` has passed; true when it is empty.
  bool flush(std::chrono::milliseconds timeout);

  // Frames lost: the queue full, the device taking nothing for a write timeout, or still
  // queued when the writer stopped.
  std::uint32_t dropped() const { return dropped_.load(); }
  std::uint32_t failures() const { return failures_.load(); }  // times the device failed
  // True once after each open of the device: the receiver should be told who is talking.
  bool take_opened() { return opened_.exchange(false); }
  const std::string& name() const { return sink_->name(); }
  void account(BufferList& buffers) const {
    buffers.add("link: frame ring", heap_bytes(ring_) + heap_bytes(captured_ns_));
    buffers.add("link: latency record", latency_.heap_bytes());
  }
  std::string last_error() const;
  // With measure_latency; read it once the writer is flushed.
  const LatencyRecord& latency() const { return latency_; }
  // Since the config's counts: wrapping at 2^32, as the status message's counters do.
  std::uint32_t commands_taken() const { return commands_taken_.load(); }
  std::uint32_t commands_refused() const { return commands_refused_.load(); }
  // True once after each `status` command.
  bool take_status_request() { return status_asked_.exchange(false); }

 private:
  void run();
  bool pop(Frame& frame, std::int64_t& captured_ns);  // waits; false when stopping
  void drop_oldest();                                 // under mutex_
  void send(const Frame& frame, std::int64_t captured_ns);
  platform::WriteResult write(const Frame& frame);
  bool open_sink();
  bool wait_backoff();
  void note_error(std::string error);
  void note_latency(std::int64_t captured_ns);
  void read_commands();

  std::unique_ptr<platform::ByteSink> sink_;
  LinkWriterConfig config_;
  std::vector<Frame> ring_;                // sized once
  std::vector<std::int64_t> captured_ns_;  // per slot of the ring
  std::size_t head_ = 0, count_ = 0;
  bool busy_ = false;  // the thread is writing a frame it took
  bool stopping_ = false;
  bool stalled_ = false;  // the last flush() timed out: the device takes nothing
  mutable std::mutex mutex_;
  std::condition_variable wake_;     // the thread: a frame, or stop
  std::condition_variable drained_;  // flush(): the ring is empty
  std::atomic<std::uint32_t> dropped_{0}, failures_{0};
  std::atomic<bool> opened_{false};
  std::string last_error_;  // under mutex_
  bool needs_delimiter_ = true;
  std::chrono::milliseconds backoff_{0};
  LatencyRecord latency_;   // the writer thread's
  CommandReader commands_;  // the writer thread's
  std::array<std::uint8_t, 256> read_buffer_{};
  std::atomic<std::uint32_t> commands_taken_{0}, commands_refused_{0};
  std::atomic<bool> status_asked_{false};
  std::thread thread_;
};

}  // namespace sh::link
