#include "link/link_latency.hpp"

#include <algorithm>
#include <cstdio>

namespace sh::link {
namespace {

LatencyRecord::Percentiles percentiles(std::vector<std::uint32_t> samples) {
  LatencyRecord::Percentiles p;
  p.frames = samples.size();
  if (samples.empty()) return p;
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) { return samples[static_cast<std::size_t>(q * double(samples.size() - 1) + 0.5)]; };
  p.p50_us = at(0.5);
  p.p99_us = at(0.99);
  p.max_us = samples.back();
  return p;
}

}  // namespace

LatencyRecord::LatencyRecord(std::size_t window) : latest_(std::max<std::size_t>(window, 1)) {
  first_.reserve(latest_.size());
}

void LatencyRecord::add(std::uint32_t us) {
  if (first_.size() < first_.capacity()) first_.push_back(us);
  latest_[count_ % latest_.size()] = us;
  ++count_;
}

LatencyRecord::Percentiles LatencyRecord::first() const {
  const std::size_t n = std::min<std::uint64_t>(latest_.size(), count_ / 2);
  return percentiles({first_.begin(), first_.begin() + static_cast<std::ptrdiff_t>(n)});
}

LatencyRecord::Percentiles LatencyRecord::last() const {
  const std::size_t n = std::min<std::uint64_t>(latest_.size(), count_ - count_ / 2);
  std::vector<std::uint32_t> samples(n);
  for (std::size_t i = 0; i < n; ++i) samples[i] = latest_[(count_ - n + i) % latest_.size()];
  return percentiles(std::move(samples));
}

std::string describe(const LatencyRecord& record) {
  std::string text;
  for (const auto& [name, p] : {std::pair{"first", record.first()}, std::pair{"last", record.last()}}) {
    if (p.frames == 0) continue;
    char window[128];
    std::snprintf(window, sizeof window, "%s%s p50 %.1f ms, p99 %.1f ms, max %.1f ms over %zu frames",
                  text.empty() ? "" : "; ", name, p.p50_us / 1000.0, p.p99_us / 1000.0, p.max_us / 1000.0, p.frames);
    text += window;
  }
  return text;
}

}  // namespace sh::link
