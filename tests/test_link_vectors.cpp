// The C++ decoder and encoder against the protocol's test vectors (tests/data/link/),
// which the Python decoder is held to as well.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "link/decoder.hpp"
#include "link/json.hpp"

namespace {

using nlohmann::json;
using namespace sh::link;

struct Vector {
  std::string name;
  std::vector<std::uint8_t> wire;
  std::string expected;  // JSON, or "-"
};

std::vector<Vector> read_vectors() {
  std::ifstream in(STEREOHAND_SOURCE_DIR "/tests/data/link/vectors.txt");
  std::vector<Vector> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Vector v;
    std::string hex;
    fields >> v.name >> hex;
    std::getline(fields >> std::ws, v.expected);
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
      v.wire.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    out.push_back(std::move(v));
  }
  return out;
}

// Numbers within 1e-3 relative or 1e-4 absolute; everything else exactly.
void expect_near(const json& want, const json& got, const std::string& where) {
  if (want.is_number() && got.is_number()) {
    const double w = want.get<double>(), g = got.get<double>();
    EXPECT_LE(std::abs(w - g), std::max(1e-4, 1e-3 * std::abs(w))) << where << ": " << w << " vs " << g;
  } else if (want.is_array() && got.is_array()) {
    ASSERT_EQ(want.size(), got.size()) << where;
    for (std::size_t i = 0; i < want.size(); ++i) expect_near(want[i], got[i], where + "[" + std::to_string(i) + "]");
  } else if (want.is_object() && got.is_object()) {
    for (const auto& [key, value] : want.items()) {
      ASSERT_TRUE(got.contains(key)) << where << ": no " << key;
      expect_near(value, got[key], where + "." + key);
    }
  } else {
    EXPECT_EQ(want, got) << where;
  }
}

std::string json_of(const Message& m, int gap, const DecoderCounts& counts) {
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* out = open_memstream(&text, &size);
  write_json(out, m, gap, counts);
  std::fclose(out);
  std::string s(text, size);
  std::free(text);
  return s;
}

TEST(LinkVectors, BothDecodersAgree) {
  const std::vector<Vector> vectors = read_vectors();
  ASSERT_GE(vectors.size(), 20u);
  int positive = 0;
  for (const Vector& v : vectors) {
    Decoder d;
    std::vector<std::string> printed;
    std::vector<Frame> again;
    d.feed(v.wire, [&](const Message& m, int gap) {
      printed.push_back(json_of(m, gap, d.counts()));
      encode(m, again.emplace_back());
    });
    const DecoderCounts& c = d.counts();
    if (v.expected == "-") {
      EXPECT_TRUE(printed.empty()) << v.name;
      const std::string counter = v.name.substr(0, v.name.find('_'));
      const std::uint64_t counted = counter == "crc"         ? c.crc_errors
                                    : counter == "malformed" ? c.malformed
                                    : counter == "skipped"   ? c.skipped
                                                             : 0;
      EXPECT_EQ(counted, counter == "ignored" ? 0u : 1u) << v.name;
      EXPECT_EQ(c.crc_errors + c.malformed + c.skipped, counted) << v.name << ": counted as something else";
      continue;
    }
    ++positive;
    ASSERT_EQ(printed.size(), 1u) << v.name;
    const json got = json::parse(printed[0]);
    expect_near(json::parse(v.expected), got, v.name);
    for (const char* key : {"time", "gap", "crc_errors", "malformed", "skipped", "gaps"})
      EXPECT_TRUE(got.contains(key)) << v.name << ": no " << key;
    EXPECT_EQ(
        std::vector<std::uint8_t>(again[0].bytes.begin(), again[0].bytes.begin() + static_cast<long>(again[0].size)),
        v.wire)
        << v.name << ": encoding the decoded message gives other bytes";
  }
  EXPECT_GE(positive, 6);
}

}  // namespace
