#pragma once
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "core/buffer_list.hpp"

// What start-up costs, part by part: the heap in use before and after each part is made
// (glibc's mallinfo2 over every arena: bytes in allocated chunks plus mmapped blocks, so
// malloc's own headers count too), and memory outside the heap a part reports itself (a
// camera's mapped buffers). The frame loop allocates nothing, so this is what the binary
// holds while it runs. Each part also lists the buffers its objects name (BufferList):
// the measure checks the list, the list says where the memory went.
namespace sh {

std::size_t heap_in_use();

class MemoryLedger {
 public:
  struct Part {
    std::string name;
    std::size_t bytes = 0;
    BufferList listed;
  };

  // Buffers of at least this size get a line of their own in the report; smaller ones are
  // summed, so that the report stays a screen long.
  static constexpr std::size_t kListedAlone = std::size_t{256} << 10;

  // Ends the part being measured, if any, and starts measuring `name`.
  void begin(std::string name);
  void end();
  void add(std::string name, std::size_t bytes);
  // The buffers of part `name`, listed after the measuring ends (the list's own strings
  // would count too). Throws sh::Error for a part never begun.
  BufferList& listed(std::string_view name);
  const std::vector<Part>& parts() const { return parts_; }
  std::size_t total() const;
  // One line per part and the total, then each part's listed buffers; throws sh::Error
  // when the total is over `limit_bytes` (0: no limit), naming both.
  void report(std::FILE* out, std::size_t limit_bytes) const;

 private:
  std::vector<Part> parts_;
  std::size_t open_at_ = 0;
  bool open_ = false;
};

}  // namespace sh
