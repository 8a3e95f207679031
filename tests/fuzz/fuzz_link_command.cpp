// libFuzzer target: the device's reader of the host's commands on any bytes, whole and in
// pieces (as a serial port or datagrams deliver them). It must never crash or read out of
// bounds; it takes only known commands, counts at most one verdict per frame, and the
// pieces give the same commands and counts as the whole.
#include <algorithm>
#include <cstdlib>
#include <vector>

#include "link/command_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sh::link;
  CommandReader whole, split;
  std::vector<CommandCode> whole_commands, split_commands;
  whole.feed({data, size}, [&](CommandCode c) {
    if (c < CommandCode::train || c > CommandCode::status) std::abort();
    whole_commands.push_back(c);
  });
  const std::size_t piece = size ? 1 + data[0] % 32 : 1;
  for (std::size_t i = 0; i < size; i += piece)
    split.feed({data + i, std::min(piece, size - i)}, [&](CommandCode c) { split_commands.push_back(c); });
  const auto frames = static_cast<std::size_t>(std::count(data, data + size, std::uint8_t{0}));
  if (whole.taken() != whole_commands.size() || whole.taken() + whole.refused() > frames) std::abort();
  if (split_commands != whole_commands || split.refused() != whole.refused()) std::abort();
  return 0;
}
