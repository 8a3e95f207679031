#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <variant>

// The pose link's wire format, version 3 (docs/protocol.md): messages, their encoding
// into COBS frames with a CRC-32, and the decoding of one frame. No allocation.
namespace sh::link {

constexpr std::uint8_t kVersion = 3;
constexpr std::size_t kHeaderBytes = 12;
constexpr std::size_t kCrcBytes = 4;
constexpr std::size_t kMaxFrame = 512;  // encoded, without the delimiter
// The longest body (header and payload) whose frame fits: COBS adds a byte per 254.
constexpr std::size_t kMaxBody = 505;
static_assert(kMaxBody + kCrcBytes + (kMaxBody + kCrcBytes) / 254 + 1 <= kMaxFrame);
constexpr int kJoints = 21;
constexpr int kPoseParams = 26;
constexpr int kStages = 5;
constexpr std::size_t kMaxTrouble = 80;  // bytes of the camera's trouble text

enum class MessageType : std::uint8_t { hello = 1, hand = 2, status = 3, command = 4 };
enum class Hand : std::uint8_t { left = 0, right = 1 };
enum class State : std::uint8_t { searching = 0, tracking = 1, lost = 2 };
enum class Stage : std::uint8_t { skin, stereo, segment, track, frame };
enum class Camera : std::uint8_t { streaming = 0, stalled = 1, lost = 2, none = 3 };
// The user's profile the device tracks with: learnt or loaded, being learnt, or the
// generic one (nothing learnt: training is asked for).
enum class Profile : std::uint8_t { ready = 0, training = 1, untrained = 2 };
// What the host asks of the device (host to device, the only message that way).
enum class CommandCode : std::uint8_t { train = 1, reload = 2, status = 3 };

// A short UTF-8 string held in place.
template <std::size_t N>
struct ShortText {
  std::array<char, N> bytes{};
  std::uint8_t size = 0;
  ShortText() = default;
  ShortText(std::string_view s);  // NOLINT: cut to N bytes
  std::string_view view() const { return {bytes.data(), size}; }
  bool operator==(const ShortText& o) const { return view() == o.view(); }
};

struct Hello {
  std::uint8_t protocol = kVersion;
  ShortText<40> firmware;
  ShortText<32> board;
  std::uint16_t width = 0, height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0, baseline_mm = 0;
  bool operator==(const Hello&) const = default;
};

// Values as they travel: joints and translation in 0.1 mm, angles in 0.0001 rad.
struct HandPose {
  std::array<std::array<float, 3>, kJoints> joints_mm{};
  std::array<float, kPoseParams> pose{};
  float size = 1;
  Hand hand = Hand::left;
  State state = State::searching;
  float confidence = 0;  // 0..1, in 1/255 steps
  std::uint32_t latency_us = 0;
  bool operator==(const HandPose&) const = default;
};

struct StageLatency {
  std::uint32_t p50_us = 0, max_us = 0;
  bool operator==(const StageLatency&) const = default;
};

struct Status {
  std::uint32_t frames_in = 0, frames_out = 0, dropped_camera = 0, dropped_pairing = 0, dropped_link = 0,
                tracking_losses = 0, link_drops = 0;
  std::array<StageLatency, kStages> latency{};
  std::optional<float> cpu_temp_c;  // in 0.01 degC steps
  Camera camera = Camera::none;
  std::uint32_t camera_losses = 0, camera_reopens = 0;
  Profile profile = Profile::ready;
  std::uint32_t commands_taken = 0, commands_refused = 0;
  ShortText<kMaxTrouble> camera_trouble;  // empty while streaming
  bool operator==(const Status&) const = default;
};

struct Command {
  CommandCode code = CommandCode::status;
  bool operator==(const Command&) const = default;
};

struct Message {
  std::uint16_t seq = 0;
  std::uint64_t t_us = 0;
  std::variant<Hello, HandPose, Status, Command> body;
  MessageType type() const { return static_cast<MessageType>(body.index() + 1); }
};

// One frame on the wire: COBS bytes, then the 0x00 delimiter.
struct Frame {
  std::array<std::uint8_t, kMaxFrame + 1> bytes;
  std::size_t size = 0;
  std::span<const std::uint8_t> wire() const { return {bytes.data(), size}; }
};

void encode(const Message& m, Frame& out);
// The frame of `body` (header and payload): CRC, COBS, delimiter. False (and an empty
// frame) when the body is longer than kMaxBody.
bool seal(std::span<const std::uint8_t> body, Frame& out);

// What became of one frame (its bytes between delimiters, the delimiter left off).
enum class Decoded { accepted, empty, malformed, crc_error, skipped };
Decoded decode_frame(std::span<const std::uint8_t> cobs, Message& out);

// A command's name on the wire's documentation and the command line: train, reload, status.
const char* command_name(CommandCode code);
std::optional<CommandCode> command_named(std::string_view name);

// CRC-32/ISO-HDLC, as zlib computes it.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

// The message's values once they have been through the wire (its rounding and clamps).
Message quantised(const Message& m);

}  // namespace sh::link
