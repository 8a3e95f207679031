// libFuzzer target: the user's saved profile (--profile: the skin model and the hand), on
// any bytes and, with the checksum made right so that the value checks see the fuzzer's
// bytes, on any body. Every failure must be an sh::Error; a profile it accepts must
// write back to the same bytes.
#include <zlib.h>

#include <cstdlib>
#include <vector>

#include "core/error.hpp"
#include "pipeline/user_profile.hpp"

namespace {

void parse(const std::vector<unsigned char>& bytes) {
  sh::UserProfile profile;
  try {
    profile = sh::profile_from_bytes(bytes, "fuzz.profile");
  } catch (const sh::Error&) {
    return;
  }
  if (sh::profile_bytes(profile) != bytes) std::abort();
  sh::describe_hand(profile.hand);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<unsigned char> bytes(data, data + size);
  parse(bytes);
  if (size < 4) return 0;
  const uLong crc = crc32(0L, bytes.data(), static_cast<uInt>(size - 4));
  for (int k = 0; k < 4; ++k) bytes[size - 4 + k] = static_cast<unsigned char>(crc >> (8 * k));
  parse(bytes);
  return 0;
}
