#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

// The buffers an object sized at start-up, named for the start-up memory report. Each
// class holding large buffers lists them in `void account(BufferList&) const`, its
// members' under a section named after them ("stereo: semi-global: path sums").
namespace sh {

// Bytes a container holds on the heap, nested containers and images (`pixels`) included.
template <typename T>
std::size_t heap_bytes(const std::vector<T>& held);
template <typename Image>
requires requires(const Image& image) {
  image.pixels;
}
std::size_t heap_bytes(const Image& image) {
  return heap_bytes(image.pixels);
}
template <typename T>
std::size_t heap_bytes(const std::vector<T>& held) {
  std::size_t bytes = held.capacity() * sizeof(T);
  if constexpr (requires(const T& element) { heap_bytes(element); })
    for (const T& element : held) bytes += heap_bytes(element);
  return bytes;
}

class BufferList {
 public:
  struct Buffer {
    std::string name;
    std::size_t bytes = 0;
  };

  // Names the buffers added while it lives "name: ...", after the enclosing sections'.
  class [[nodiscard]] Section {
   public:
    Section(BufferList& list, std::string_view name) : list_(list), kept_(list.prefix_.size()) {
      list.prefix_.append(name).append(": ");
    }
    ~Section() { list_.prefix_.resize(kept_); }
    Section(const Section&) = delete;
    Section& operator=(const Section&) = delete;

   private:
    BufferList& list_;
    std::size_t kept_;
  };

  Section section(std::string_view name) { return Section(*this, name); }
  void add(std::string_view name, std::size_t bytes) { buffers_.push_back({prefix_ + std::string(name), bytes}); }
  template <typename Held>
  requires requires(const Held& held) { heap_bytes(held); }
  void add(std::string_view name, const Held& held) { add(name, heap_bytes(held)); }

  const std::vector<Buffer>& buffers() const { return buffers_; }
  std::size_t total() const {
    std::size_t sum = 0;
    for (const Buffer& b : buffers_) sum += b.bytes;
    return sum;
  }

 private:
  std::string prefix_;
  std::vector<Buffer> buffers_;
};

}  // namespace sh
