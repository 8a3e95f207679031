#include "core/memory_ledger.hpp"

#include <malloc.h>

#include "core/error.hpp"

namespace sh {
namespace {

std::string size_text(std::size_t bytes) {
  char s[32];
  if (bytes < (1 << 20))
    std::snprintf(s, sizeof s, "%.0f KiB", double(bytes) / (1 << 10));
  else
    std::snprintf(s, sizeof s, "%.1f MiB", double(bytes) / (1 << 20));
  return s;
}

// The part's buffers of kListedAlone or more, one a line, and the rest summed.
void report_listed(std::FILE* out, const MemoryLedger::Part& part) {
  const std::vector<BufferList::Buffer>& buffers = part.listed.buffers();
  if (buffers.empty()) return;
  std::fprintf(out, "memory: %s %s, of which listed %s:\n", part.name.c_str(), size_text(part.bytes).c_str(),
               size_text(part.listed.total()).c_str());
  std::size_t small_bytes = 0;
  int small = 0;
  for (const BufferList::Buffer& b : buffers) {
    if (b.bytes >= MemoryLedger::kListedAlone) {
      std::fprintf(out, "  %9s  %s\n", size_text(b.bytes).c_str(), b.name.c_str());
    } else {
      small_bytes += b.bytes;
      ++small;
    }
  }
  if (small > 0)
    std::fprintf(out, "  %9s  other: %d buffer%s under %s\n", size_text(small_bytes).c_str(), small,
                 small == 1 ? "" : "s", size_text(MemoryLedger::kListedAlone).c_str());
}

}  // namespace

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void MemoryLedger::begin(std::string name) {
  end();
  parts_.push_back({std::move(name), 0, {}});
  open_at_ = heap_in_use();
  open_ = true;
}

void MemoryLedger::end() {
  if (!open_) return;
  const std::size_t now = heap_in_use();
  parts_.back().bytes = now > open_at_ ? now - open_at_ : 0;  // a part that freed more than it kept
  open_ = false;
}

void MemoryLedger::add(std::string name, std::size_t bytes) {
  end();
  parts_.push_back({std::move(name), bytes, {}});
}

BufferList& MemoryLedger::listed(std::string_view name) {
  for (Part& p : parts_)
    if (p.name == name) return p.listed;
  throw Error("memory: no part named '" + std::string(name) + "'");
}

std::size_t MemoryLedger::total() const {
  std::size_t sum = 0;
  for (const Part& p : parts_) sum += p.bytes;
  return sum;
}

void MemoryLedger::report(std::FILE* out, std::size_t limit_bytes) const {
  std::string line = "memory:";
  for (const Part& p : parts_) line += " " + p.name + " " + size_text(p.bytes) + ",";
  line += " total " + size_text(total());
  if (limit_bytes > 0) line += " of the board's " + size_text(limit_bytes);
  std::fprintf(out, "%s\n", line.c_str());
  for (const Part& p : parts_) report_listed(out, p);
  if (limit_bytes > 0 && total() > limit_bytes)
    throw Error("start-up memory " + size_text(total()) + " is over the board's limit of " + size_text(limit_bytes) +
                " (--memory-limit)");
}

}  // namespace sh
