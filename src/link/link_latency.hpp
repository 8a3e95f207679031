#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sh::link {

// Per-frame latencies (microseconds) in fixed memory: the first `window` and the latest
// `window` of them, so that a long run's start and end can be compared.
class LatencyRecord {
 public:
  explicit LatencyRecord(std::size_t window = 10000);
  void add(std::uint32_t us);
  std::uint64_t count() const { return count_; }

  struct Percentiles {
    std::size_t frames = 0;
    std::uint32_t p50_us = 0, p99_us = 0, max_us = 0;
  };
  // Over the first and the last min(window, count / 2) frames (the two halves of a short
  // run). They sort copies: for the report at the end, not for the frame loop.
  Percentiles first() const;
  Percentiles last() const;
  std::size_t heap_bytes() const { return (first_.capacity() + latest_.capacity()) * sizeof(std::uint32_t); }

 private:
  std::vector<std::uint32_t> first_, latest_;  // latest_ is a ring
  std::uint64_t count_ = 0;
};

// "first p50 1.2 ms, p99 3.4 ms, max 5.6 ms over 1000 frames; last ..." (one frame: no first).
std::string describe(const LatencyRecord& record);

}  // namespace sh::link
