#pragma once
#include <cstdio>

#include "link/decoder.hpp"

namespace sh::link {

// One line of JSON for an accepted message, as docs/protocol.md gives it: the receiver's
// time, the message, its sequence gap and the decoder's running totals.
void write_json(std::FILE* out, const Message& m, int gap, const DecoderCounts& counts);

}  // namespace sh::link
