// libFuzzer target: the pose link's stream decoder on any bytes, and (the CRC made right,
// so that the payload parsers see the fuzzer's bytes) on any frame body. It must never
// crash or read out of bounds, and whatever it accepts must encode back to a frame that
// decodes to the same message.
#include <cstdlib>
#include <vector>

#include "link/decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sh::link;
  Decoder whole, split;
  std::vector<Frame> whole_messages, split_messages;
  const auto check = [&](const Message& m, int) {
    Frame f;
    encode(m, f);
    Message again;
    if (decode_frame({f.bytes.data(), f.size - 1}, again) != Decoded::accepted) std::abort();
    Frame g;
    encode(again, g);
    if (g.size != f.size || !std::equal(f.bytes.begin(), f.bytes.begin() + static_cast<long>(f.size), g.bytes.begin()))
      std::abort();
    whole_messages.push_back(f);
  };
  whole.feed({data, size}, check);
  Frame sealed;
  if (seal({data, size}, sealed)) {
    Decoder bodies;
    bodies.feed(sealed.wire(), check);
  }
  // The same bytes in pieces, as a serial port delivers them: the same messages.
  const std::size_t piece = size ? 1 + data[0] % 64 : 1;
  for (std::size_t i = 0; i < size; i += piece)
    split.feed({data + i, std::min(piece, size - i)},
               [&](const Message& m, int) { encode(m, split_messages.emplace_back()); });
  const DecoderCounts& a = whole.counts();
  const DecoderCounts& b = split.counts();
  if (a.accepted != b.accepted || a.crc_errors != b.crc_errors || a.malformed != b.malformed ||
      a.skipped != b.skipped || a.gaps != b.gaps)
    std::abort();
  for (std::size_t i = 0; i < split_messages.size(); ++i) {
    const Frame& x = split_messages[i];
    const Frame& y = whole_messages[i];  // the whole stream's come first
    if (x.size != y.size || !std::equal(x.bytes.begin(), x.bytes.begin() + static_cast<long>(x.size), y.bytes.begin()))
      std::abort();
  }
  return 0;
}
