#pragma once
#include <cstdint>
#include <optional>

#include "link/protocol.hpp"

namespace sh::link {

// What a receiver has seen of a stream so far (docs/protocol.md, "Decoding").
struct DecoderCounts {
  std::uint64_t accepted = 0, crc_errors = 0, malformed = 0, skipped = 0, gaps = 0;
};

// Splits a byte stream at the 0x00 delimiters and decodes each frame. Resynchronises by
// itself: bytes of a damaged frame are lost up to the next delimiter, nothing more. Fixed
// memory: a frame longer than the protocol allows is dropped as it arrives.
class Decoder {
 public:
  // Calls on_message(const Message&, int gap) for every accepted message of `bytes`.
  template <typename OnMessage>
  void feed(std::span<const std::uint8_t> bytes, OnMessage&& on_message) {
    for (std::uint8_t b : bytes) {
      if (b != 0) {
        if (size_ < buffer_.size()) buffer_[size_] = b;
        ++size_;
        continue;
      }
      if (end_frame()) on_message(message_, last_gap_);
    }
  }
  const DecoderCounts& counts() const { return counts_; }

 private:
  bool end_frame();  // true when the frame just ended was accepted
  void note_sequence(std::uint16_t seq);

  std::array<std::uint8_t, kMaxFrame + 1> buffer_{};
  std::size_t size_ = 0;  // bytes since the last delimiter, kept or not
  Message message_;
  std::optional<std::uint16_t> last_seq_;
  int last_gap_ = 0;
  DecoderCounts counts_;
};

}  // namespace sh::link
