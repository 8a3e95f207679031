#include "pipeline/user_profile.hpp"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.hpp"

namespace sh {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'U', 'S', 'E', 'R', '\r', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr int kHandValues = 1 + track::kShapeParams;  // size, then the proportions
constexpr std::size_t kHeader = 8 + 4 * 4;
constexpr std::size_t kSize = kHeader + SkinModel::kBins + 4 * kHandValues + 4;

void put_u32(std::vector<unsigned char>& bytes, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<unsigned char>(v >> (8 * k)));
}

std::uint32_t get_u32(const std::vector<unsigned char>& bytes, std::size_t at) {
  return static_cast<std::uint32_t>(bytes[at] | bytes[at + 1] << 8 | bytes[at + 2] << 16 |
                                    static_cast<std::uint32_t>(bytes[at + 3]) << 24);
}

std::uint32_t crc_of(const std::vector<unsigned char>& bytes, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(0L, bytes.data(), static_cast<uInt>(n)));
}

track::HandShape hand_from(const std::vector<unsigned char>& bytes, std::size_t at, const std::string& path) {
  float v[kHandValues];
  for (int i = 0; i < kHandValues; ++i) {
    const std::uint32_t u = get_u32(bytes, at + 4 * i);
    std::memcpy(&v[i], &u, 4);
  }
  track::HandShape hand;
  hand.scale = v[0];
  for (int i = 0; i < track::kShapeParams; ++i) hand.proportions[i] = v[1 + i];
  const bool in_range =
      hand.scale >= 0.5f && hand.scale <= 1.5f && track::clamp_proportions(hand.proportions) == hand.proportions;
  if (!in_range) throw Error("profile '" + path + "' holds a hand shape out of range");
  return hand;
}

}  // namespace

// Layout (little endian): magic (8 bytes), version, skin levels per channel, skin bins,
// hand values (u32 each); the skin table (bins bytes); the hand (f32 each: size, then
// the proportions in track::ShapeParam order); CRC-32 of all that came before.
std::vector<unsigned char> profile_bytes(const UserProfile& profile) {
  std::vector<unsigned char> bytes(kMagic, kMagic + 8);
  for (const std::uint32_t v : {kVersion, static_cast<std::uint32_t>(SkinModel::kLevels),
                                static_cast<std::uint32_t>(SkinModel::kBins), static_cast<std::uint32_t>(kHandValues)})
    put_u32(bytes, v);
  bytes.insert(bytes.end(), profile.skin.table().begin(), profile.skin.table().end());
  std::vector<float> hand{profile.hand.scale};
  hand.insert(hand.end(), profile.hand.proportions.begin(), profile.hand.proportions.end());
  for (const float f : hand) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put_u32(bytes, u);
  }
  put_u32(bytes, crc_of(bytes, bytes.size()));
  return bytes;
}

void save_profile(const std::string& path, const UserProfile& profile) {
  const std::vector<unsigned char> bytes = profile_bytes(profile);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw Error("cannot write the profile '" + path + "'");
}

UserProfile load_profile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("profile '" + path + "' cannot be opened");
  return profile_from_bytes({std::istreambuf_iterator<char>(in), {}}, path);
}

UserProfile profile_from_bytes(const std::vector<unsigned char>& bytes, const std::string& path) {
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw Error("'" + path + "' is not a stereohand profile");
  if (get_u32(bytes, 8) != kVersion)
    throw Error("profile '" + path + "' has version " + std::to_string(get_u32(bytes, 8)) + ", this build reads " +
                std::to_string(kVersion));
  if (get_u32(bytes, 12) != SkinModel::kLevels || get_u32(bytes, 16) != SkinModel::kBins ||
      get_u32(bytes, 20) != kHandValues || bytes.size() != kSize)
    throw Error("profile '" + path + "' has the wrong size (" + std::to_string(bytes.size()) + " bytes)");
  if (crc_of(bytes, kSize - 4) != get_u32(bytes, kSize - 4))
    throw Error("profile '" + path + "' is corrupt (checksum mismatch)");
  std::array<std::uint8_t, SkinModel::kBins> table;
  std::memcpy(table.data(), bytes.data() + kHeader, SkinModel::kBins);
  return {SkinModel::from_table(table), hand_from(bytes, kHeader + SkinModel::kBins, path)};
}

std::string describe_hand(const track::HandShape& hand) {
  const HandJoints j = track::pose_joints(track::Pose{}, hand);
  auto distance = [&](int a, int b) { return joint_distance(j[a], j[b]); };
  char line[256];
  int n = std::snprintf(line, sizeof line, "hand: size %.3f, palm %.0f x %.0f mm, fingers (mm, thumb .. little)",
                        hand.scale, distance(0, 9), distance(13, 1));
  for (int f = 4; f >= 0 && n < static_cast<int>(sizeof line); --f)
    n += std::snprintf(line + n, sizeof line - n, " %.0f/%.0f/%.0f", distance(1 + 4 * f, 2 + 4 * f),
                       distance(2 + 4 * f, 3 + 4 * f), distance(3 + 4 * f, 4 + 4 * f));
  return line;
}

}  // namespace sh
