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

}  // namespace

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void MemoryLedger::begin(std::string name) {
  end();
  parts_.push_back({std::move(name), 0});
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
  parts_.push_back({std::move(name), bytes});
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
  if (limit_bytes > 0 && total() > limit_bytes)
    throw Error("start-up memory " + size_text(total()) + " is over the board's limit of " + size_text(limit_bytes) +
                " (--memory-limit)");
}

}  // namespace sh
