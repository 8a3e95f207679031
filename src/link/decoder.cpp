#include "link/decoder.hpp"

namespace sh::link {

bool Decoder::end_frame() {
  const std::size_t size = size_;
  size_ = 0;
  const Decoded d = size > kMaxFrame ? Decoded::malformed : decode_frame({buffer_.data(), size}, message_);
  switch (d) {
    case Decoded::accepted: break;
    case Decoded::empty: return false;
    case Decoded::malformed: ++counts_.malformed; return false;
    case Decoded::crc_error: ++counts_.crc_errors; return false;
    case Decoded::skipped:  // a later version's message: it was not lost
      ++counts_.skipped;
      note_sequence(message_.seq);
      return false;
  }
  ++counts_.accepted;
  note_sequence(message_.seq);
  return true;
}

void Decoder::note_sequence(std::uint16_t seq) {
  // A number behind the last, or far ahead of it, is a device that started again.
  const int ahead = last_seq_ ? static_cast<std::uint16_t>(seq - *last_seq_) : 1;
  last_gap_ = ahead >= 1 && ahead <= 32768 ? ahead - 1 : 0;
  counts_.gaps += last_gap_;
  last_seq_ = seq;
}

}  // namespace sh::link
