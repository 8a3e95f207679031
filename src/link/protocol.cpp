#include "link/protocol.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace sh::link {
namespace {

static_assert(std::endian::native == std::endian::little, "the wire is little-endian; add byte swaps for this target");

constexpr float kMm = 10;      // 0.1 mm steps
constexpr float kRad = 10000;  // 0.0001 rad steps
constexpr std::int16_t kNoTemperature = std::numeric_limits<std::int16_t>::min();

// Rounded to the step, clamped to the field; what is not a number travels as 0.
float on_wire(float v, float steps, float lo, float hi) {
  return std::isfinite(v) ? std::clamp(std::round(v * steps), lo, hi) : 0.f;
}

std::int16_t to_i16(float v, float steps) {
  return static_cast<std::int16_t>(on_wire(v, steps, -32768.f, 32767.f));
}

// Bytes of one body, written in order.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  template <typename T>
  void put(T v) {
    std::memcpy(out_.data() + n_, &v, sizeof v);
    n_ += sizeof v;
  }
  void text(std::string_view s) {
    put(static_cast<std::uint8_t>(s.size()));
    std::memcpy(out_.data() + n_, s.data(), s.size());
    n_ += s.size();
  }
  std::size_t size() const { return n_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

// Reads what Writer wrote; `ok()` turns false at the first read past the end.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  template <typename T>
  T get() {
    T v{};
    if (n_ + sizeof v > in_.size()) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, in_.data() + n_, sizeof v);
    n_ += sizeof v;
    return v;
  }
  template <std::size_t N>
  ShortText<N> text() {
    const std::size_t size = get<std::uint8_t>();
    ShortText<N> t;
    if (size > N || n_ + size > in_.size()) {
      ok_ = false;
      return t;
    }
    std::memcpy(t.bytes.data(), in_.data() + n_, size);
    t.size = static_cast<std::uint8_t>(size);
    n_ += size;
    return t;
  }
  bool done() const { return ok_ && n_ == in_.size(); }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

void put_body(Writer& w, const Hello& h) {
  w.put(h.protocol);
  w.text(h.firmware.view());
  w.text(h.board.view());
  w.put(h.width);
  w.put(h.height);
  for (float v : {h.fx, h.fy, h.cx, h.cy, h.baseline_mm}) w.put(v);
}

void put_body(Writer& w, const HandPose& h) {
  for (const auto& j : h.joints_mm)
    for (float v : j) w.put(to_i16(v, kMm));
  for (int i = 0; i < kPoseParams; ++i) w.put(to_i16(h.pose[i], i < 3 ? kMm : kRad));
  w.put(static_cast<std::uint16_t>(on_wire(h.size, 10000, 0, 65535)));
  w.put(static_cast<std::uint8_t>(h.hand));
  w.put(static_cast<std::uint8_t>(h.state));
  w.put(static_cast<std::uint8_t>(on_wire(h.confidence, 255, 0, 255)));
  w.put(h.latency_us);
}

void put_body(Writer& w, const Status& s) {
  for (std::uint32_t v : {s.frames_in, s.frames_out, s.dropped_camera, s.dropped_pairing, s.dropped_link,
                          s.tracking_losses, s.link_drops})
    w.put(v);
  for (const StageLatency& l : s.latency) {
    w.put(l.p50_us);
    w.put(l.max_us);
  }
  const float t = s.cpu_temp_c.value_or(0);
  w.put(s.cpu_temp_c ? std::max(to_i16(t, 100), static_cast<std::int16_t>(kNoTemperature + 1)) : kNoTemperature);
  w.put(static_cast<std::uint8_t>(s.camera));
  w.put(s.camera_losses);
  w.put(s.camera_reopens);
  w.put(static_cast<std::uint8_t>(s.profile));
  w.put(s.commands_taken);
  w.put(s.commands_refused);
  w.text(s.camera_trouble.view());
}

void put_body(Writer& w, const Command& c) {
  w.put(static_cast<std::uint8_t>(c.code));
}

// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int extra = b < 0x80 ? 0 : (b & 0xE0) == 0xC0 ? 1 : (b & 0xF0) == 0xE0 ? 2 : (b & 0xF8) == 0xF0 ? 3 : -1;
    if (extra < 0 || i + static_cast<std::size_t>(extra) >= s.size()) return false;
    std::uint32_t code = extra == 0 ? b : b & (0x3F >> extra);
    for (int k = 1; k <= extra; ++k) {
      const auto c = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((c & 0xC0) != 0x80) return false;
      code = code << 6 | (c & 0x3F);
    }
    static constexpr std::uint32_t least[] = {0, 0x80, 0x800, 0x10000};
    if (code < least[extra] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(extra) + 1;
  }
  return true;
}

bool get_body(Reader& r, Hello& h) {
  h.protocol = r.get<std::uint8_t>();
  h.firmware = r.text<40>();
  h.board = r.text<32>();
  h.width = r.get<std::uint16_t>();
  h.height = r.get<std::uint16_t>();
  for (float* v : {&h.fx, &h.fy, &h.cx, &h.cy, &h.baseline_mm}) *v = r.get<float>();
  return r.done() && is_utf8(h.firmware.view()) && is_utf8(h.board.view());
}

bool get_body(Reader& r, HandPose& h) {
  for (auto& j : h.joints_mm)
    for (float& v : j) v = r.get<std::int16_t>() / kMm;
  for (int i = 0; i < kPoseParams; ++i) h.pose[i] = r.get<std::int16_t>() / (i < 3 ? kMm : kRad);
  h.size = r.get<std::uint16_t>() / 10000.f;
  const auto hand = r.get<std::uint8_t>();
  const auto state = r.get<std::uint8_t>();
  h.confidence = r.get<std::uint8_t>() / 255.f;
  h.latency_us = r.get<std::uint32_t>();
  h.hand = static_cast<Hand>(hand);
  h.state = static_cast<State>(state);
  return r.done() && hand <= 1 && state <= 2;
}

bool get_body(Reader& r, Status& s) {
  for (std::uint32_t* v : {&s.frames_in, &s.frames_out, &s.dropped_camera, &s.dropped_pairing, &s.dropped_link,
                           &s.tracking_losses, &s.link_drops})
    *v = r.get<std::uint32_t>();
  for (StageLatency& l : s.latency) {
    l.p50_us = r.get<std::uint32_t>();
    l.max_us = r.get<std::uint32_t>();
  }
  const auto t = r.get<std::int16_t>();
  s.cpu_temp_c.reset();
  if (t != kNoTemperature) s.cpu_temp_c = t / 100.f;
  const auto camera = r.get<std::uint8_t>();
  s.camera = static_cast<Camera>(camera);
  s.camera_losses = r.get<std::uint32_t>();
  s.camera_reopens = r.get<std::uint32_t>();
  const auto profile = r.get<std::uint8_t>();
  s.profile = static_cast<Profile>(profile);
  s.commands_taken = r.get<std::uint32_t>();
  s.commands_refused = r.get<std::uint32_t>();
  s.camera_trouble = r.text<kMaxTrouble>();
  return r.done() && camera <= static_cast<std::uint8_t>(Camera::none) &&
         profile <= static_cast<std::uint8_t>(Profile::untrained) && is_utf8(s.camera_trouble.view());
}

bool get_body(Reader& r, Command& c) {
  const auto code = r.get<std::uint8_t>();
  c.code = static_cast<CommandCode>(code);
  return r.done() && code >= static_cast<std::uint8_t>(CommandCode::train) &&
         code <= static_cast<std::uint8_t>(CommandCode::status);
}

// COBS: each run of non-zero bytes (at most 254) is preceded by its length + 1.
std::size_t cobs_encode(std::span<const std::uint8_t> in, std::uint8_t* out) {
  std::size_t code_at = 0, n = 1;
  std::uint8_t code = 1;
  for (std::uint8_t b : in) {
    if (b != 0) {
      out[n++] = b;
      ++code;
    }
    if (b == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = n++;
      code = 1;
    }
  }
  out[code_at] = code;
  return n;
}

// Returns the decoded size, or 0 when `in` is not COBS.
std::size_t cobs_decode(std::span<const std::uint8_t> in, std::uint8_t* out) {
  std::size_t i = 0, n = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0 || i + code - 1 > in.size()) return 0;
    for (int k = 1; k < code; ++k) {
      if (in[i] == 0) return 0;
      out[n++] = in[i++];
    }
    if (code != 0xFF && i < in.size()) out[n++] = 0;
  }
  return n;
}

}  // namespace

// Cut at a character's start, so that a long name stays UTF-8.
template <std::size_t N>
ShortText<N>::ShortText(std::string_view s) {
  std::size_t n = std::min(s.size(), N);
  while (n < s.size() && n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  size = static_cast<std::uint8_t>(n);
  std::copy_n(s.data(), n, bytes.data());  // an empty view's data() may be null
}
template struct ShortText<40>;
template struct ShortText<32>;
template struct ShortText<kMaxTrouble>;

const char* command_name(CommandCode code) {
  switch (code) {
    case CommandCode::train: return "train";
    case CommandCode::reload: return "reload";
    case CommandCode::status: break;
  }
  return "status";
}

std::optional<CommandCode> command_named(std::string_view name) {
  for (const CommandCode c : {CommandCode::train, CommandCode::reload, CommandCode::status})
    if (name == command_name(c)) return c;
  return std::nullopt;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  return static_cast<std::uint32_t>(::crc32(0, bytes.data(), static_cast<uInt>(bytes.size())));
}

void encode(const Message& m, Frame& out) {
  std::array<std::uint8_t, kMaxFrame> body;
  Writer w(body);
  w.put(kVersion);
  w.put(static_cast<std::uint8_t>(m.type()));
  w.put(m.seq);
  w.put(m.t_us);
  std::visit([&](const auto& b) { put_body(w, b); }, m.body);
  seal({body.data(), w.size()}, out);
}

bool seal(std::span<const std::uint8_t> body, Frame& out) {
  out.size = 0;
  if (body.size() > kMaxBody) return false;
  std::array<std::uint8_t, kMaxBody + kCrcBytes> with_crc;
  std::copy(body.begin(), body.end(), with_crc.begin());
  const std::uint32_t crc = crc32(body);
  std::memcpy(with_crc.data() + body.size(), &crc, sizeof crc);
  out.size = cobs_encode({with_crc.data(), body.size() + kCrcBytes}, out.bytes.data());
  out.bytes[out.size++] = 0;
  return true;
}

Decoded decode_frame(std::span<const std::uint8_t> cobs, Message& out) {
  if (cobs.empty()) return Decoded::empty;
  if (cobs.size() > kMaxFrame) return Decoded::malformed;
  std::array<std::uint8_t, kMaxFrame> body;
  const std::size_t n = cobs_decode(cobs, body.data());
  if (n < kHeaderBytes + kCrcBytes) return Decoded::malformed;
  std::uint32_t crc;
  std::memcpy(&crc, body.data() + n - kCrcBytes, sizeof crc);
  if (crc != crc32({body.data(), n - kCrcBytes})) return Decoded::crc_error;
  Reader header({body.data(), kHeaderBytes});
  const auto version = header.get<std::uint8_t>();
  const auto type = header.get<std::uint8_t>();
  out.seq = header.get<std::uint16_t>();
  out.t_us = header.get<std::uint64_t>();
  if (version != kVersion) return Decoded::malformed;
  Reader payload({body.data() + kHeaderBytes, n - kHeaderBytes - kCrcBytes});
  bool ok = false;
  switch (static_cast<MessageType>(type)) {
    case MessageType::hello: ok = get_body(payload, out.body.emplace<Hello>()); break;
    case MessageType::hand: ok = get_body(payload, out.body.emplace<HandPose>()); break;
    case MessageType::status: ok = get_body(payload, out.body.emplace<Status>()); break;
    case MessageType::command: ok = get_body(payload, out.body.emplace<Command>()); break;
    default: return Decoded::skipped;
  }
  return ok ? Decoded::accepted : Decoded::malformed;
}

Message quantised(const Message& m) {
  Frame f;
  encode(m, f);
  Message q;
  decode_frame({f.bytes.data(), f.size - 1}, q);
  return q;
}

}  // namespace sh::link
