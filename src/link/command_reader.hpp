#pragma once
#include <cstdint>
#include <span>

#include "link/decoder.hpp"

namespace sh::link {

// The device's end of the host's commands: the bytes the link carries back, split into
// frames as any receiver does. Whatever is not a well-formed command (damaged, too long,
// an unknown type or command, a device's message echoed back) is counted as refused and
// ignored; empty frames are neither. Fixed memory, no allocation.
class CommandReader {
 public:
  // Calls on_command(CommandCode) for every command in `bytes`.
  template <typename OnCommand>
  void feed(std::span<const std::uint8_t> bytes, OnCommand&& on_command) {
    decoder_.feed(bytes, [&](const Message& m, int) {
      if (const Command* c = std::get_if<Command>(&m.body)) {
        ++taken_;
        on_command(c->code);
      } else {
        ++wrong_type_;
      }
    });
  }
  std::uint32_t taken() const { return taken_; }
  std::uint32_t refused() const {
    const DecoderCounts& c = decoder_.counts();
    return static_cast<std::uint32_t>(c.malformed + c.crc_errors + c.skipped) + wrong_type_;
  }

 private:
  Decoder decoder_;
  std::uint32_t taken_ = 0, wrong_type_ = 0;
};

}  // namespace sh::link
