#pragma once
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

// What start-up costs, part by part: the heap in use before and after each part is made
// (glibc's mallinfo2 over every arena: bytes in allocated chunks plus mmapped blocks, so
// malloc's own headers count too), and memory outside the heap a part reports itself (a
// camera's mapped buffers). The frame loop allocates nothing, so this is what the binary
// holds while it runs.
namespace sh {

std::size_t heap_in_use();

class MemoryLedger {
 public:
  struct Part {
    std::string name;
    std::size_t bytes = 0;
  };

  // Ends the part being measured, if any, and starts measuring `name`.
  void begin(std::string name);
  void end();
  void add(std::string name, std::size_t bytes);
  const std::vector<Part>& parts() const { return parts_; }
  std::size_t total() const;
  // One line per part and the total; throws sh::Error when the total is over
  // `limit_bytes` (0: no limit), naming both.
  void report(std::FILE* out, std::size_t limit_bytes) const;

 private:
  std::vector<Part> parts_;
  std::size_t open_at_ = 0;
  bool open_ = false;
};

}  // namespace sh
