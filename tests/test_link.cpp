// The pose link: the protocol's encoding, the stream decoder under damage, the writer's
// queue and reopening, a real tty (a pseudo-terminal pair) with the device's termios, and
// the frame loop's side with a camera that goes away and frames that come stale.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <random>
#include <thread>

#include "expect_error.hpp"
#include "fake_camera.hpp"
#include "link/command_reader.hpp"
#include "link/decoder.hpp"
#include "link/link_tools.hpp"
#include "link/link_writer.hpp"
#include "link/pose_link.hpp"
#include "link/protocol.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/status_line.hpp"
#include "platform/byte_link.hpp"
#include "platform/serial_port.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/thermal.hpp"
#include "quarter_rig.hpp"
#include "synth/synth_source.hpp"

namespace {

using namespace sh::link;
using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

Hello sample_hello() {
  Hello h;
  h.firmware = std::string_view("v0.1-12-gabcdef0");
  h.board = std::string_view("rpi5");
  h.width = 640;
  h.height = 480;
  h.fx = h.fy = 822.79041f;
  h.cx = 318.47345f;
  h.cy = 250.31296f;
  h.baseline_mm = 120.054f;
  return h;
}

// A hand with every value drawn, some beyond what the wire carries.
HandPose random_hand(std::mt19937& rng) {
  std::uniform_real_distribution<float> mm(-4000, 4000), rad(-3.5f, 3.5f), unit(0, 1);
  HandPose h;
  for (auto& j : h.joints_mm)
    for (float& v : j) v = mm(rng);
  for (int i = 0; i < kPoseParams; ++i) h.pose[i] = i < 3 ? mm(rng) : rad(rng);
  h.size = 0.5f + unit(rng);
  h.hand = unit(rng) < 0.5f ? Hand::left : Hand::right;
  h.state = static_cast<State>(rng() % 3);
  h.confidence = unit(rng);
  h.latency_us = static_cast<std::uint32_t>(rng());
  return h;
}

// Up to `chars` characters of one to four bytes of UTF-8, some of them escaped in JSON.
std::string random_utf8(std::mt19937& rng, std::uint32_t chars) {
  static constexpr std::string_view pieces[] = {"a", "\"", "\\", "\n", "\xc3\xa9", "\xe2\x80\x94", "\xf0\x9d\x84\x9e"};
  std::string s;
  for (std::uint32_t i = 0, n = rng() % (chars + 1); i < n; ++i) s += pieces[rng() % std::size(pieces)];
  return s;
}

Status random_status(std::mt19937& rng) {
  Status s;
  for (std::uint32_t* v : {&s.frames_in, &s.frames_out, &s.dropped_camera, &s.dropped_pairing, &s.dropped_link,
                           &s.tracking_losses, &s.link_drops})
    *v = static_cast<std::uint32_t>(rng());
  for (StageLatency& l : s.latency) l = {static_cast<std::uint32_t>(rng()), static_cast<std::uint32_t>(rng())};
  if (rng() % 2) s.cpu_temp_c = std::uniform_real_distribution<float>(-40, 125)(rng);
  s.camera = static_cast<Camera>(rng() % 4);
  s.camera_losses = static_cast<std::uint32_t>(rng());
  s.camera_reopens = static_cast<std::uint32_t>(rng());
  s.profile = static_cast<Profile>(rng() % 3);
  s.commands_taken = static_cast<std::uint32_t>(rng());
  s.commands_refused = static_cast<std::uint32_t>(rng());
  s.camera_trouble = std::string_view(random_utf8(rng, 40));  // cut to 80 bytes
  return s;
}

Message random_message(std::mt19937& rng, std::uint16_t seq) {
  Message m{seq, rng(), HandPose{}};
  switch (rng() % 5) {
    case 0: m.body = sample_hello(); break;
    case 1: m.body = random_status(rng); break;
    case 2: m.body = Command{static_cast<CommandCode>(1 + rng() % 3)}; break;
    default: m.body = random_hand(rng);
  }
  return m;
}

bool same(const Message& a, const Message& b) {
  return a.seq == b.seq && a.t_us == b.t_us && a.body == b.body;
}

Bytes wire(const Message& m) {
  Frame f;
  encode(m, f);
  return {f.bytes.begin(), f.bytes.begin() + static_cast<long>(f.size)};
}

std::vector<Message> decode_all(const Bytes& stream, Decoder& decoder) {
  std::vector<Message> out;
  decoder.feed(stream, [&](const Message& m, int) { out.push_back(m); });
  return out;
}

TEST(LinkProtocol, CrcIsCrc32IsoHdlc) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0xCBF43926u);
}

TEST(LinkProtocol, EveryMessageTypeRoundTrips) {
  std::mt19937 rng(1);
  for (int i = 0; i < 300; ++i) {
    const Message sent = random_message(rng, static_cast<std::uint16_t>(i));
    const Message q = quantised(sent);
    Decoder decoder;
    const std::vector<Message> got = decode_all(wire(sent), decoder);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_TRUE(same(got[0], q)) << "message " << i;
    EXPECT_EQ(wire(got[0]), wire(sent)) << "message " << i;  // decoding loses nothing more
    EXPECT_EQ(got[0].type(), sent.type());
  }
}

TEST(LinkProtocol, QuantisesAsTheSpecificationSays) {
  HandPose h;
  h.joints_mm[0] = {12.34f, -0.05f, 5000.f};
  h.pose[0] = -3276.8f;
  h.pose[3] = 1.23456f;
  h.pose[4] = -4.f;
  h.size = 1.02345f;
  h.confidence = 0.8f;
  const Message m = quantised({0, 0, h});
  const auto& q = std::get<HandPose>(m.body);
  EXPECT_FLOAT_EQ(q.joints_mm[0][0], 12.3f);
  EXPECT_FLOAT_EQ(q.joints_mm[0][1], -0.1f);  // halves away from zero
  EXPECT_FLOAT_EQ(q.joints_mm[0][2], 3276.7f);
  EXPECT_FLOAT_EQ(q.pose[0], -3276.8f);
  EXPECT_FLOAT_EQ(q.pose[3], 1.2346f);
  EXPECT_FLOAT_EQ(q.pose[4], -3.2768f);
  EXPECT_FLOAT_EQ(q.size, 1.0235f);  // halves away from zero
  EXPECT_FLOAT_EQ(q.confidence, 204 / 255.f);
}

// The camera's fields travel as they are; a trouble text too long is cut on a character's
// start, so that it stays UTF-8.
TEST(LinkProtocol, StatusCarriesTheCamera) {
  Status s;
  s.camera = Camera::lost;
  s.camera_losses = 3;
  s.camera_reopens = 2;
  s.camera_trouble = std::string_view("camera lost: /dev/video0: VIDIOC_DQBUF: No such device; reopening in 0.5 s");
  EXPECT_EQ(std::get<Status>(quantised({1, 2, s}).body), s);
  std::string text = "x";
  for (int i = 0; i < 50; ++i) text += "\xc3\xa9";  // 2 bytes each: byte 80 is a second byte
  s.camera_trouble = std::string_view(text);
  EXPECT_EQ(s.camera_trouble.view(), std::string_view(text).substr(0, 79));
  EXPECT_EQ(std::get<Status>(quantised({1, 2, s}).body), s);
  EXPECT_EQ(Status{}.camera, Camera::none);
}

// A status body whose camera and profile codes and trouble's bytes are these, CRC made right.
Decoded decode_status_camera(std::uint8_t camera, std::string_view trouble, std::uint8_t profile = 0) {
  constexpr std::size_t kCamera = kHeaderBytes + 70;  // after counters, latencies, temperature
  constexpr std::size_t kProfile = kCamera + 1 + 8;   // after losses, reopens
  Bytes body(kProfile + 1 + 8 + 1);                   // commands taken, refused; the trouble's length
  body[0] = kVersion;
  body[1] = static_cast<std::uint8_t>(MessageType::status);
  body[kCamera] = camera;
  body[kProfile] = profile;
  body.back() = static_cast<std::uint8_t>(trouble.size());
  body.insert(body.end(), trouble.begin(), trouble.end());
  Frame f;
  EXPECT_TRUE(seal(body, f));
  Message m;
  return decode_frame({f.bytes.data(), f.size - 1}, m);
}

TEST(LinkDecoder, RejectsAStatusWithABadCamera) {
  EXPECT_EQ(decode_status_camera(3, ""), Decoded::accepted);
  EXPECT_EQ(decode_status_camera(2, std::string(80, 't')), Decoded::accepted);
  EXPECT_EQ(decode_status_camera(4, ""), Decoded::malformed);  // no such state
  EXPECT_EQ(decode_status_camera(2, std::string(81, 't')), Decoded::malformed);
  for (std::string_view bad : {"lost: \xc3", "\xff", "\xed\xa0\x80", "\xc0\xaf"})  // cut, invalid, surrogate, overlong
    EXPECT_EQ(decode_status_camera(2, bad), Decoded::malformed) << bad;
  EXPECT_EQ(decode_status_camera(3, "", 2), Decoded::accepted);   // untrained
  EXPECT_EQ(decode_status_camera(3, "", 3), Decoded::malformed);  // no such profile state
}

TEST(LinkProtocol, FitsTheUartBudget) {
  std::mt19937 rng(2);
  const std::size_t hand = wire({0, 0, random_hand(rng)}).size();
  Status longest_status = random_status(rng);
  longest_status.camera_trouble = std::string_view(std::string(kMaxTrouble, 't'));
  const std::size_t status = wire({0, 0, longest_status}).size();
  Hello longest = sample_hello();
  longest.firmware = std::string_view(std::string(40, 'v'));
  longest.board = std::string_view(std::string(32, 'b'));
  const std::size_t hello = wire({0, 0, longest}).size();
  EXPECT_EQ(hand, 205u);
  EXPECT_EQ(status, 187u);
  EXPECT_EQ(wire({0, 0, Status{}}).size(), 107u);  // no trouble
  EXPECT_EQ(wire({0, 0, Command{CommandCode::train}}).size(), 19u);
  EXPECT_EQ(hello, 117u);
  EXPECT_EQ(wire({0, 0, sample_hello()}).size(), 45u + 16 + 4);
  // 115200 baud 8N1 carries 11520 bytes/s; the spec promises 40 % to spare.
  const double per_second = 30.0 * hand + status + hello / 2.0;
  EXPECT_LE(per_second, 0.6 * 11520) << per_second << " bytes/s";
}

Bytes command_wire(CommandCode code, std::uint16_t seq = 0) {
  return wire({seq, 0, Command{code}});
}

// Every command comes out once; everything else is refused and counted, empty frames not.
TEST(CommandReader, TakesCommandsAndCountsWhatIsNot) {
  Bytes stream{0, 0};  // empty frames: a host ending a partial frame
  for (CommandCode c : {CommandCode::train, CommandCode::reload, CommandCode::status}) {
    const Bytes w = command_wire(c);
    stream.insert(stream.end(), w.begin(), w.end());
  }
  Bytes damaged = command_wire(CommandCode::train);
  damaged[3] ^= 0x40;                           // a CRC error
  Bytes echoed = wire({1, 0, sample_hello()});  // a device's message
  Bytes oversized(601, 0x11);                   // no delimiter for 600 bytes
  oversized.back() = 0;
  for (const Bytes* b : {&damaged, &echoed, &oversized}) stream.insert(stream.end(), b->begin(), b->end());
  Bytes body{kVersion, static_cast<std::uint8_t>(MessageType::command), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 9};
  Frame f;
  ASSERT_TRUE(seal(body, f));  // command 9: none such
  stream.insert(stream.end(), f.wire().begin(), f.wire().end());
  body[1] = 77;  // a later version's message type
  ASSERT_TRUE(seal(body, f));
  stream.insert(stream.end(), f.wire().begin(), f.wire().end());
  CommandReader reader;
  std::vector<CommandCode> got;
  for (std::uint8_t b : stream) reader.feed({&b, 1}, [&](CommandCode c) { got.push_back(c); });
  EXPECT_EQ(got, (std::vector{CommandCode::train, CommandCode::reload, CommandCode::status}));
  EXPECT_EQ(reader.taken(), 3u);
  EXPECT_EQ(reader.refused(), 5u);
  EXPECT_EQ(command_named("reload"), CommandCode::reload);
  EXPECT_FALSE(command_named("dance"));
  EXPECT_STREQ(command_name(CommandCode::train), "train");
}

TEST(LinkDecoder, RejectsWhatIsNotAFrame) {
  Decoder d;
  std::mt19937 rng(3);
  Bytes good = wire({7, 1, random_hand(rng)});
  Bytes junk(5000, 0x55);
  junk.push_back(0);
  EXPECT_TRUE(decode_all(junk, d).empty());
  EXPECT_EQ(d.counts().malformed, 1u);  // over 512 bytes: dropped as it came
  EXPECT_TRUE(decode_all({0, 0, 0, 1, 2, 0}, d).empty());
  EXPECT_EQ(d.counts().malformed, 2u);  // too short
  good[20] ^= 0x10;
  EXPECT_TRUE(decode_all(good, d).empty());
  EXPECT_EQ(d.counts().crc_errors, 1u);
  EXPECT_EQ(d.counts().accepted, 0u);
}

TEST(LinkDecoder, CountsSequenceGapsAndRestarts) {
  Decoder d;
  Bytes stream;
  for (int seq : {65534, 65535, 0, 3, 4, 100, 2}) {
    const Bytes w = wire({static_cast<std::uint16_t>(seq), 0, sample_hello()});
    stream.insert(stream.end(), w.begin(), w.end());
  }
  std::vector<int> gaps;
  d.feed(stream, [&](const Message&, int gap) { gaps.push_back(gap); });
  EXPECT_EQ(gaps, (std::vector<int>{0, 0, 0, 2, 0, 95, 0}));
  EXPECT_EQ(d.counts().gaps, 97u);
}

// One damage to a stream of frames, and the frames it may cost.
struct Damage {
  Bytes stream;
  std::vector<bool> may_lose;  // per frame
};

Damage damage(const std::vector<Bytes>& frames, std::mt19937& rng) {
  std::vector<std::size_t> start;
  Bytes stream;
  for (const Bytes& f : frames) {
    start.push_back(stream.size());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // The frame that byte p belongs to; a frame's delimiter is its last byte.
  const auto frame_of = [&](std::size_t p) {
    return static_cast<std::size_t>(std::upper_bound(start.begin(), start.end(), p) - start.begin()) - 1;
  };
  Damage d{stream, std::vector<bool>(frames.size(), false)};
  const auto lose = [&](std::size_t p) {
    const std::size_t k = frame_of(p);
    d.may_lose[k] = true;
    if (stream[p] == 0 && k + 1 < frames.size()) d.may_lose[k + 1] = true;  // glued to the next
  };
  const std::size_t p = rng() % stream.size();
  switch (rng() % 6) {
    case 0:  // bit flips
      for (int i = 0, n = 1 + static_cast<int>(rng() % 3); i < n; ++i) {
        const std::size_t q = std::min(stream.size() - 1, p + rng() % 8);
        lose(q);
        d.stream[q] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      }
      break;
    case 1: {  // dropped bytes
      const std::size_t n = std::min<std::size_t>(1 + rng() % 20, stream.size() - p);
      for (std::size_t q = p; q < p + n; ++q) lose(q);
      d.stream.erase(d.stream.begin() + static_cast<long>(p), d.stream.begin() + static_cast<long>(p + n));
      break;
    }
    case 2: {  // junk inserted before byte p
      Bytes junk(1 + rng() % 40);
      for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
      d.may_lose[frame_of(p)] = true;
      d.stream.insert(d.stream.begin() + static_cast<long>(p), junk.begin(), junk.end());
      break;
    }
    case 3:  // truncated
      d.may_lose[frame_of(p)] = true;
      d.stream.resize(p);
      for (std::size_t k = frame_of(p); k < frames.size(); ++k) d.may_lose[k] = true;
      break;
    case 4:  // joined mid-stream
      for (std::size_t k = 0; k <= frame_of(p); ++k) d.may_lose[k] = true;
      d.stream.erase(d.stream.begin(), d.stream.begin() + static_cast<long>(p));
      break;
    case 5: {  // two frames glued: a delimiter lost
      const std::size_t k = rng() % (frames.size() - 1);
      const std::size_t delimiter = start[k + 1] - 1;
      lose(delimiter);
      d.stream.erase(d.stream.begin() + static_cast<long>(delimiter));
      break;
    }
  }
  return d;
}

TEST(LinkDecoder, LosesOnlyTheDamagedFramesAndAcceptsNoCorruptOne) {
  std::mt19937 rng(4);
  int lost_undamaged = 0, corrupt_accepted = 0;
  long accepted = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    std::vector<Message> sent;
    std::vector<Bytes> frames;
    for (int i = 0, n = 2 + static_cast<int>(rng() % 8); i < n; ++i) {
      sent.push_back(random_message(rng, static_cast<std::uint16_t>(i)));
      frames.push_back(wire(sent.back()));
    }
    const Damage d = damage(frames, rng);
    Decoder decoder;
    std::vector<bool> got(sent.size(), false);
    for (const Message& m : decode_all(d.stream, decoder)) {
      ++accepted;
      if (m.seq >= sent.size() || !same(m, quantised(sent[m.seq])))
        ++corrupt_accepted;
      else
        got[m.seq] = true;
    }
    for (std::size_t k = 0; k < sent.size(); ++k) lost_undamaged += !got[k] && !d.may_lose[k];
  }
  EXPECT_EQ(corrupt_accepted, 0);
  EXPECT_EQ(lost_undamaged, 0);
  EXPECT_GT(accepted, 10000);
}

// A ByteSink that the test holds shut or open, fails on demand and records what it took.
class FakeSink final : public sh::platform::ByteSink {
 public:
  void open() override {
    std::lock_guard lock(mutex);
    ++opens;
    if (refuse_open) throw sh::Error("fake: not there");
    open_ = true;
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  sh::platform::WriteResult write(std::span<const std::uint8_t> bytes, std::chrono::milliseconds) override {
    std::unique_lock lock(mutex);
    released.wait(lock, [&] { return !hold; });
    if (fail_writes) return sh::platform::WriteResult::failed;
    taken.insert(taken.end(), bytes.begin(), bytes.end());
    return sh::platform::WriteResult::written;
  }
  const std::string& name() const override { return name_; }
  bool reads() const override { return reads_back; }
  std::size_t read(std::span<std::uint8_t> into) override {
    std::lock_guard lock(mutex);
    const std::size_t n = std::min(into.size(), incoming.size());
    std::copy_n(incoming.begin(), n, into.begin());
    incoming.erase(incoming.begin(), incoming.begin() + static_cast<long>(n));
    return n;
  }
  void send_back(const Bytes& bytes) {
    std::lock_guard lock(mutex);
    incoming.insert(incoming.end(), bytes.begin(), bytes.end());
  }
  void set(bool FakeSink::*flag, bool value) {
    {
      std::lock_guard lock(mutex);
      this->*flag = value;
    }
    released.notify_all();
  }

  std::mutex mutex;
  std::condition_variable released;
  bool hold = false, fail_writes = false, refuse_open = false, reads_back = false;
  int opens = 0;
  Bytes taken, incoming;

 private:
  std::atomic<bool> open_{false};
  std::string name_ = "fake";
};

Frame frame_of(std::uint16_t seq) {
  Frame f;
  encode({seq, seq, sample_hello()}, f);
  return f;
}

TEST(LatencyRecord, KeepsTheFirstAndTheLatestFrames) {
  sh::link::LatencyRecord record(100);
  for (std::uint32_t us = 1; us <= 1000; ++us) record.add(us);
  EXPECT_EQ(record.count(), 1000u);
  const auto first = record.first(), last = record.last();
  EXPECT_EQ(first.frames, 100u);
  EXPECT_EQ(first.p50_us, 51u);
  EXPECT_EQ(first.p99_us, 99u);
  EXPECT_EQ(first.max_us, 100u);
  EXPECT_EQ(last.frames, 100u);
  EXPECT_EQ(last.p50_us, 951u);
  EXPECT_EQ(last.max_us, 1000u);
  sh::link::LatencyRecord short_run(100);
  for (std::uint32_t us : {1000u, 2000u, 3000u}) short_run.add(us);
  EXPECT_EQ(sh::link::describe(short_run),
            "first p50 1.0 ms, p99 1.0 ms, max 1.0 ms over 1 frames; last p50 3.0 ms, p99 3.0 ms, max 3.0 ms over 2 "
            "frames");
}

// Frames pushed with their capture time are timed from it to their last byte written.
TEST(LinkWriter, MeasuresCaptureToTheLastByteWritten) {
  LinkWriter writer(sh::platform::make_sink("file:/dev/null"), {.measure_latency = true});
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  const std::int64_t captured = std::chrono::duration_cast<std::chrono::nanoseconds>(now - 20ms).count();
  writer.push(frame_of(0), captured);
  writer.push(frame_of(1));  // no capture time: a status or hello
  ASSERT_TRUE(writer.flush(2s));
  ASSERT_EQ(writer.latency().count(), 1u);
  EXPECT_GE(writer.latency().last().p50_us, 20000u);
}

// What the host sends back is read while the writer idles: the commands reach the
// callback, a status command is kept for the frame loop, and the rest is counted.
TEST(LinkWriter, ReadsTheHostsCommandsWhileIdle) {
  auto owned = std::make_unique<FakeSink>();
  FakeSink& sink = *owned;
  sink.reads_back = true;
  std::mutex mutex;
  std::vector<CommandCode> heard;
  LinkWriter writer(std::move(owned), {.on_command = [&](CommandCode c) {
                      std::lock_guard lock(mutex);
                      heard.push_back(c);
                    }});
  writer.push(frame_of(0));  // the device opens with the first frame
  ASSERT_TRUE(writer.flush(2s));
  Bytes back = command_wire(CommandCode::train);
  const Bytes status = command_wire(CommandCode::status);
  back.insert(back.end(), status.begin(), status.end());
  back.insert(back.end(), {0x42, 0x42, 0});  // noise
  sink.send_back(back);
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (writer.commands_refused() == 0 && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(writer.commands_taken(), 2u);
  EXPECT_EQ(writer.commands_refused(), 1u);
  EXPECT_TRUE(writer.take_status_request());
  EXPECT_FALSE(writer.take_status_request());
  std::lock_guard lock(mutex);
  EXPECT_EQ(heard, (std::vector{CommandCode::train, CommandCode::status}));
}

TEST(LinkWriter, DropsTheOldestWhenTheLinkStallsAndNeverBlocksThePusher) {
  auto owned = std::make_unique<FakeSink>();
  FakeSink& sink = *owned;
  sink.hold = true;  // the device takes nothing
  LinkWriter writer(std::move(owned), {.queue_frames = 8});
  // The writer thread holds one frame in its stalled write; pushes go on regardless.
  for (int i = 0; i < 100; ++i) writer.push(frame_of(static_cast<std::uint16_t>(i)));
  EXPECT_GE(writer.dropped(), 100u - 8 - 1);
  sink.set(&FakeSink::hold, false);
  EXPECT_TRUE(writer.flush(5s));
  Decoder d;
  const std::vector<Message> got = decode_all(sink.taken, d);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().seq, 99);  // the newest survived
  EXPECT_EQ(got.size() + writer.dropped(), 100u);
  EXPECT_EQ(d.counts().crc_errors + d.counts().malformed, 0u);
}

TEST(LinkWriter, ReopensAFailedDeviceAndResends) {
  auto owned = std::make_unique<FakeSink>();
  FakeSink& sink = *owned;
  LinkWriter writer(std::move(owned), {.queue_frames = 64, .first_backoff = 1ms, .max_backoff = 4ms});
  writer.push(frame_of(0));
  ASSERT_TRUE(writer.flush(5s));
  sink.set(&FakeSink::refuse_open, true);
  sink.set(&FakeSink::fail_writes, true);  // cable out
  writer.push(frame_of(1));
  while (writer.failures() == 0) std::this_thread::sleep_for(1ms);
  sink.set(&FakeSink::fail_writes, false);
  while (true) {  // several refused opens, backing off
    std::lock_guard lock(sink.mutex);
    if (sink.opens >= 4) break;
  }
  EXPECT_FALSE(writer.last_error().empty());
  sink.set(&FakeSink::refuse_open, false);  // plugged back in
  writer.push(frame_of(2));
  ASSERT_TRUE(writer.flush(5s));
  EXPECT_TRUE(writer.take_opened());
  Decoder d;
  std::vector<int> seqs;
  for (const Message& m : decode_all(sink.taken, d)) seqs.push_back(m.seq);
  EXPECT_EQ(seqs, (std::vector<int>{0, 1, 2}));  // the frame the failure caught was sent again
  EXPECT_EQ(writer.dropped(), 0u);
}

// A device that opens but takes no byte (a full disk, a reader gone from a pipe): the
// writer backs off between attempts instead of spinning, and still stops.
TEST(LinkWriter, BacksOffWhenADeviceOpensButFailsEveryWrite) {
  auto owned = std::make_unique<FakeSink>();
  FakeSink& sink = *owned;
  sink.fail_writes = true;
  LinkWriter writer(std::move(owned), {.queue_frames = 4, .first_backoff = 10ms, .max_backoff = 40ms});
  writer.push(frame_of(0));
  std::this_thread::sleep_for(300ms);
  // Without a back-off: hundreds of thousands; with it, at most 300 / 10 + 1.
  EXPECT_GE(writer.failures(), 3u);
  EXPECT_LE(writer.failures(), 31u);
  std::lock_guard lock(sink.mutex);
  EXPECT_LE(sink.opens, static_cast<int>(writer.failures()) + 1);  // one open per failure
}  // and the writer stops

TEST(LinkSpec, NamesWhatIsWrong) {
  using sh::platform::make_sink;
  expect_error([] { make_sink("bogus:x"); }, "unknown kind 'bogus'");
  expect_error([] { make_sink("serial:"); }, "expected serial:PATH");
  expect_error([] { make_sink("serial:/dev/ttyS0,fast"); }, "baud rate 'fast'");
  expect_error([] { make_sink("udp:localhost"); }, "udp:HOST:PORT");
  expect_error([] { make_sink("udp:localhost:70000"); }, "UDP port '70000'");
  EXPECT_EQ(make_sink("serial:/dev/ttyGS0")->name(), "serial /dev/ttyGS0");
  EXPECT_EQ(make_sink("udp:127.0.0.1:5005")->name(), "udp 127.0.0.1:5005");
  auto missing = make_sink("serial:/nonexistent/tty,921600");
  expect_error([&] { missing->open(); }, "/nonexistent/tty");
}

TEST(LinkThermal, ReadsTheCpuZone) {
  const auto root = std::filesystem::temp_directory_path() / ("sh-thermal-" + std::to_string(::getpid()));
  for (auto [zone, type, temp] :
       {std::tuple{"thermal_zone0", "acpitz", "27800"}, std::tuple{"thermal_zone1", "cpu-thermal", "47250"}}) {
    std::filesystem::create_directories(root / zone);
    std::ofstream(root / zone / "type") << type << "\n";
    std::ofstream(root / zone / "temp") << temp << "\n";
  }
  EXPECT_FLOAT_EQ(sh::platform::Thermometer(root.string()).celsius().value_or(0), 47.25f);
  EXPECT_FALSE(sh::platform::Thermometer((root / "none").string()).celsius());
  std::filesystem::remove_all(root);
}

}  // namespace

namespace {

// A pseudo-terminal pair whose slave is reached through a symlink the test can point at
// a new pair, as a USB serial port comes back at the same name.
class PtyPort {
 public:
  PtyPort() : dir_(std::filesystem::temp_directory_path() / ("sh-pty-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~PtyPort() {
    unplug();
    std::filesystem::remove_all(dir_);
  }
  std::string path() const { return (dir_ / "port").string(); }
  int plug() {
    int slave = -1;
    if (::openpty(&master_, &slave, nullptr, nullptr, nullptr) != 0) return -1;
    const std::string target = ::ttyname(slave);
    ::close(slave);
    const auto staged = dir_ / "staged";
    std::filesystem::remove(staged);
    std::filesystem::create_symlink(target, staged);
    std::filesystem::rename(staged, dir_ / "port");
    return master_;
  }
  void unplug() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  std::filesystem::path dir_;
  int master_ = -1;
};

// Reads the master side of whichever pair is plugged in, decoding as it goes.
class PtyReader {
 public:
  void start(int master) {
    stop();
    thread_ = std::thread([this, master] {
      std::uint8_t buffer[1024];
      while (!stopping_) {
        pollfd p{master, POLLIN, 0};
        if (::poll(&p, 1, 10) <= 0) continue;
        const ssize_t n = ::read(master, buffer, sizeof buffer);
        if (n <= 0) continue;
        std::lock_guard lock(mutex_);
        decoder_.feed({buffer, static_cast<std::size_t>(n)}, [&](const Message& m, int) { seqs_.push_back(m.seq); });
      }
    });
  }
  void stop() {
    if (!thread_.joinable()) return;
    stopping_ = true;
    thread_.join();
    stopping_ = false;
  }
  ~PtyReader() { stop(); }
  std::vector<int> seqs() {
    std::lock_guard lock(mutex_);
    return seqs_;
  }
  DecoderCounts counts() {
    std::lock_guard lock(mutex_);
    return decoder_.counts();
  }

 private:
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  Decoder decoder_;
  std::vector<int> seqs_;
};

TEST(LinkTty, SetsRawModeAndAnyBaudRate) {
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  for (int baud : {9600, 115200}) {
    sh::platform::configure_serial(slave, "pty", baud, false);
    EXPECT_EQ(sh::platform::serial_baud(slave), baud);
  }
  termios t{};
  ASSERT_EQ(::tcgetattr(slave, &t), 0);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  EXPECT_EQ(t.c_cflag & (CSIZE | PARENB | CSTOPB | CRTSCTS), static_cast<tcflag_t>(CS8));
  // A rate termios has no constant for, through the kernel's termios2; and a high one
  // (which qemu-user's termios translation loses too).
  const bool any_baud = sh::platform::takes_any_baud(slave);
  if (any_baud)
    for (int baud : {250000, 921600}) {
      sh::platform::configure_serial(slave, "pty", baud, false);
      EXPECT_EQ(sh::platform::serial_baud(slave), baud);
    }
  ::close(slave);
  ::close(master);
  if (!any_baud) GTEST_SKIP() << "no termios2 here (qemu-user does not emulate it): 250000 and 921600 baud untested";
}

// A serial port carries the host's commands: `stereohand command` writes one, and the
// device's serial sink reads what the host wrote.
TEST(LinkTty, CarriesTheHostsCommands) {
  PtyPort port;
  const int master = port.plug();
  ASSERT_GE(master, 0);
  ASSERT_EQ(::fcntl(master, F_SETFL, O_NONBLOCK), 0);  // nothing there fails the test, not hangs it
  const auto commands_in = [](const auto& read_some) {
    CommandReader reader;
    std::vector<CommandCode> got;
    for (int tries = 0; tries < 100 && got.empty(); ++tries) {
      std::uint8_t buffer[64];
      const std::size_t n = read_some(buffer);
      if (n == 0) std::this_thread::sleep_for(10ms);
      reader.feed({buffer, n}, [&](CommandCode c) { got.push_back(c); });
    }
    return got;
  };
  send_command({"reload", "serial:" + port.path()});
  EXPECT_EQ(commands_in([&](std::uint8_t* into) {
              const ssize_t n = ::read(master, into, 64);
              return n > 0 ? static_cast<std::size_t>(n) : 0u;
            }),
            std::vector{CommandCode::reload});
  const auto sink = sh::platform::make_sink("serial:" + port.path());
  sink->open();
  ASSERT_TRUE(sink->reads());
  const Bytes train = command_wire(CommandCode::train);
  ASSERT_EQ(::write(master, train.data(), train.size()), static_cast<ssize_t>(train.size()));
  EXPECT_EQ(commands_in([&](std::uint8_t* into) { return sink->read({into, 64}); }), std::vector{CommandCode::train});
  EXPECT_EQ(sh::platform::make_sink("file:/dev/null")->reads(), false);
}

// The device's writer on a real tty at 115200 whose other end goes away mid-stream and
// comes back: it reopens, carries on, and the pusher never waits.
TEST(LinkTty, WriterSurvivesThePortClosingMidStream) {
  PtyPort port;
  PtyReader reader;
  reader.start(port.plug());
  LinkWriter writer(sh::platform::make_sink("serial:" + port.path() + ",115200"),
                    {.queue_frames = 32, .first_backoff = 5ms, .max_backoff = 20ms});
  std::chrono::nanoseconds longest{0};
  constexpr int frames = 300, unplug_at = 100, plug_at = 150;
  for (int i = 0; i < frames; ++i) {
    if (i == unplug_at) {
      reader.stop();
      port.unplug();
    }
    if (i == plug_at) reader.start(port.plug());
    const auto t0 = std::chrono::steady_clock::now();
    writer.push(frame_of(static_cast<std::uint16_t>(i)));
    longest = std::max(longest, std::chrono::steady_clock::now() - t0);
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(writer.flush(5s)) << writer.last_error();
  // The last bytes through the pty, within a deadline.
  for (int i = 0; i < 500 && (reader.seqs().empty() || reader.seqs().back() != frames - 1); ++i)
    std::this_thread::sleep_for(10ms);
  reader.stop();
  const std::vector<int> seqs = reader.seqs();
  ASSERT_FALSE(seqs.empty());
  EXPECT_TRUE(std::is_sorted(seqs.begin(), seqs.end()));
  EXPECT_EQ(std::adjacent_find(seqs.begin(), seqs.end()), seqs.end());  // none twice
  EXPECT_EQ(seqs.back(), frames - 1);
  // While the writer reopens, the ring may drop some of the first frames after the return.
  const auto before = std::count_if(seqs.begin(), seqs.end(), [](int s) { return s < unplug_at; });
  const auto after = std::count_if(seqs.begin(), seqs.end(), [](int s) { return s >= plug_at; });
  EXPECT_GE(before, unplug_at - 5);
  EXPECT_GE(after, (frames - plug_at) * 9 / 10);
  EXPECT_GE(writer.failures(), 1u);
  EXPECT_EQ(reader.counts().crc_errors, 0u);
  RecordProperty("longest_push_us", static_cast<int>(longest.count() / 1000));
  std::printf("longest push %.1f us, %u dropped, %u failures\n", longest.count() / 1e3, writer.dropped(),
              writer.failures());
}

}  // namespace

namespace {

// A file for a link to write, its messages decoded once the link is gone.
class LinkFile {
 public:
  explicit LinkFile(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("sh-" + name + "-" + std::to_string(::getpid()) + ".bin")) {}
  std::string spec() const { return "file:" + path_.string(); }
  std::vector<Message> messages(Decoder& decoder) const {
    std::ifstream in(path_, std::ios::binary);
    const Bytes bytes{std::istreambuf_iterator<char>(in), {}};
    std::filesystem::remove(path_);
    return decode_all(bytes, decoder);
  }

 private:
  std::filesystem::path path_;
};

template <typename Body>
std::vector<Body> bodies_of(const std::vector<Message>& messages) {
  std::vector<Body> out;
  for (const Message& m : messages)
    if (const Body* b = std::get_if<Body>(&m.body)) out.push_back(*b);
  return out;
}

// The profile's state goes out at once; a status command brings a status with the next
// training frame (idle) or tracked frame, the commands counted in it.
TEST(LinkPoses, SaysTheProfilesStateAndAnswersAStatusCommand) {
  auto owned = std::make_unique<FakeSink>();
  FakeSink& sink = *owned;
  sink.reads_back = true;
  LinkWriter writer(std::move(owned));
  PoseLink poses(writer, make_hello(640, 480, 800, 800, 320, 240, 60));
  poses.note_profile(Profile::training);
  ASSERT_TRUE(writer.flush(5s));
  const auto ask_status = [&](std::uint32_t taken) {
    sink.send_back(command_wire(CommandCode::status));
    const auto end = std::chrono::steady_clock::now() + 5s;
    while (writer.commands_taken() < taken && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(1ms);
  };
  poses.idle();  // nothing asked, nothing due: no status
  ask_status(1);
  poses.idle();
  ask_status(2);
  poses.frame({sh::StereoFrame{}, sh::track::TrackResult{}, 0, 0.02, 1, 64, {}, sh::SourceHealth{}});
  ASSERT_TRUE(writer.flush(5s));
  Decoder d;
  std::lock_guard lock(sink.mutex);
  const std::vector<Status> statuses = bodies_of<Status>(decode_all(sink.taken, d));
  ASSERT_EQ(statuses.size(), 3u);
  EXPECT_EQ(statuses[0].profile, Profile::training);
  EXPECT_EQ(statuses[0].commands_taken, 0u);
  EXPECT_EQ(statuses[1].commands_taken, 1u);
  EXPECT_EQ(statuses[1].frames_out, 0u);
  EXPECT_EQ(statuses[2].profile, Profile::training);
  EXPECT_EQ(statuses[2].commands_taken, 2u);
  EXPECT_EQ(statuses[2].frames_out, 1u);
}

// The frame loop's side: a hand message per frame, a hello once the device opens, and a
// status at the end carrying the source's drops.
TEST(LinkPoses, SendsHandsHelloAndTheSourcesDrops) {
  const LinkFile file("poses");
  {
    LinkWriter writer(sh::platform::make_sink(file.spec()));
    PoseLink poses(writer, make_hello(640, 480, 800, 800, 320, 240, 60));
    sh::StereoFrame frame;
    sh::track::TrackResult result;
    result.state = sh::track::TrackState::tracking;
    result.confidence = 0.5f;
    sh::SourceHealth health;
    for (int n = 0; n < 3; ++n) {
      frame.timestamp_ns = n * 33'000'000LL;
      health.drops = {static_cast<std::uint32_t>(n), 2};
      poses.frame({frame, result, n, 0.02, 1, 64, {}, health});
      if (n == 0) {
        ASSERT_TRUE(writer.flush(5s));  // opened by now: this frame or the next brings the hello
      }
    }
    poses.finish();
  }
  Decoder d;
  std::vector<Message> got = file.messages(d);
  ASSERT_EQ(got.size(), 5u);  // three hands and a hello, then the status
  std::vector<std::uint64_t> hand_times;
  int hellos = 0;
  for (std::size_t i = 0; i + 1 < got.size(); ++i) {
    if (got[i].type() == MessageType::hello) {
      ++hellos;
      EXPECT_EQ(std::get<Hello>(got[i].body).width, 640);
    } else {
      ASSERT_EQ(got[i].type(), MessageType::hand);
      EXPECT_EQ(std::get<HandPose>(got[i].body).state, State::tracking);
      hand_times.push_back(got[i].t_us);
    }
  }
  EXPECT_EQ(hellos, 1);
  EXPECT_EQ(hand_times, (std::vector<std::uint64_t>{0, 33'000, 66'000}));
  const auto& status = std::get<Status>(got[4].body);
  EXPECT_EQ(status.frames_out, 3u);
  EXPECT_EQ(status.dropped_camera, 2u);
  EXPECT_EQ(status.dropped_pairing, 2u);
  EXPECT_EQ(status.frames_in, 5u);
  EXPECT_EQ(status.camera, Camera::none);
  EXPECT_TRUE(status.camera_trouble.view().empty());
  EXPECT_EQ(d.counts().gaps, 0u);
}

// A camera unplugged mid-stream for longer than a second, then back: the status sent
// while it is gone says so and names it, the last one says it streams again; stale frames
// send no hand.
TEST(LinkPoses, StatusShowsALostCameraAndItsReturn) {
  using sh::test::FakeCamera;
  const LinkFile file("camera-poses");
  {
    auto owned = std::make_unique<FakeCamera>("/dev/video9", 16, 2);
    FakeCamera& camera = *owned;
    camera.script = {{FakeCamera::Kind::frame, 0, 0}, {FakeCamera::Kind::lost, 0, 0}};
    sh::platform::SideBySideSource source(std::move(owned),
                                          {.stall_timeout = 30ms, .first_backoff = 5ms, .max_backoff = 20ms});
    LinkWriter writer(sh::platform::make_sink(file.spec()));
    PoseLink poses(writer, make_hello(8, 2, 10, 10, 4, 1, 60));
    const sh::track::TrackResult result;
    int n = 0;
    const auto stale = [&] {
      const sh::StereoFrame* f = source.next();
      poses.frame({*f, result, n++, 0.02, 1, 64, {}, source.health()});
      return f->stale;
    };
    ASSERT_FALSE(stale());
    camera.failing_opens = 1'000'000;
    for (const auto back = std::chrono::steady_clock::now() + 1200ms; std::chrono::steady_clock::now() < back;)
      ASSERT_TRUE(stale());    // past the first status, a second after the start
    camera.failing_opens = 0;  // plugged back in
    for (int i = 0; i < 100 && stale(); ++i) {
    }
    poses.finish();
  }
  Decoder d;
  const std::vector<Message> got = file.messages(d);
  EXPECT_EQ(bodies_of<HandPose>(got).size(), 2u);  // the frames before and after
  const std::vector<Status> statuses = bodies_of<Status>(got);
  ASSERT_GE(statuses.size(), 2u);
  const Status& gone = statuses.front();
  EXPECT_EQ(gone.camera, Camera::lost);
  EXPECT_EQ(gone.camera_losses, 1u);
  EXPECT_EQ(gone.camera_reopens, 0u);
  EXPECT_EQ(gone.frames_out, 1u);
  EXPECT_NE(gone.camera_trouble.view().find("camera lost: /dev/video9"), std::string_view::npos)
      << gone.camera_trouble.view();
  const Status& back = statuses.back();
  EXPECT_EQ(back.camera, Camera::streaming);
  EXPECT_EQ(back.camera_losses, 1u);
  EXPECT_EQ(back.camera_reopens, 1u);
  EXPECT_EQ(back.frames_out, 2u);
  EXPECT_TRUE(back.camera_trouble.view().empty()) << back.camera_trouble.view();
  EXPECT_EQ(d.counts().malformed + d.counts().crc_errors, 0u);
}

// Generated frames, some stale as a camera source marks them: the last fresh frame again
// (a blank one before the first).
class StallingSource final : public sh::StereoSource {
 public:
  StallingSource(const sh::synth::SynthOptions& o, std::vector<bool> stale) : synth_(o), stale_(std::move(stale)) {
    frame_.left = frame_.right = sh::ImageU8(o.rig.width, o.rig.height, 3);
  }
  int width() const override { return synth_.width(); }
  int height() const override { return synth_.height(); }
  const sh::StereoFrame* next() override {
    if (next_ == stale_.size()) return nullptr;
    const bool stale = stale_[next_++];
    if (!stale) frame_ = *synth_.next();
    frame_.stale = stale;
    return &frame_;
  }

 private:
  sh::synth::SynthSource synth_;
  std::vector<bool> stale_;
  std::size_t next_ = 0;
  sh::StereoFrame frame_;
};

// What the sinks were given, frame by frame.
struct Outcomes final : sh::PoseSink {
  std::vector<double> seconds;
  std::vector<sh::track::TrackResult> results;
  std::vector<std::uint64_t> times_us;
  void frame(const sh::FrameOutcome& o) override {
    seconds.push_back(o.seconds + o.stages.skin + o.stages.track);
    results.push_back(o.result);
    times_us.push_back(static_cast<std::uint64_t>(o.frame.timestamp_ns / 1000));
  }
};

// A stale frame is not processed again: the sinks get the last fresh frame's result (the
// tracker's initial one before any) and no pipeline time, the link sends no hand for it.
TEST(LinkPoses, StaleFramesAreNotProcessedAgain) {
  sh::synth::SynthOptions o;
  o.rig = sh::test::quarter_rig();
  o.frames = 2;
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.num_disparities = 64;
  sh::HandPipeline pipeline(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  StallingSource source(o, {true, false, true, true, false});
  Outcomes outcomes;
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* out = open_memstream(&text, &size);
  sh::StatusLine status(out, 5, true);
  const LinkFile file("stale-poses");
  {
    LinkWriter writer(sh::platform::make_sink(file.spec()));
    PoseLink poses(writer, make_hello(160, 120, o.rig.fx, o.rig.fy, o.rig.cx, o.rig.cy, 120));
    sh::PoseSink* const sinks[] = {&outcomes, &status, &poses};
    EXPECT_EQ(sh::run_frames(source, pipeline, 5, sinks), 5);
  }
  std::fclose(out);
  const std::string printed(text, size);
  std::free(text);
  ASSERT_EQ(outcomes.seconds.size(), 5u);
  for (int stale : {0, 2, 3}) EXPECT_EQ(outcomes.seconds[stale], 0) << stale;
  for (int fresh : {1, 4}) EXPECT_GT(outcomes.seconds[fresh], 0) << fresh;
  EXPECT_EQ(outcomes.results[0].state, sh::track::TrackState::searching);
  EXPECT_EQ(outcomes.results[0].smoothed, sh::track::TrackResult{}.smoothed);
  for (int stale : {2, 3}) EXPECT_EQ(outcomes.results[stale].smoothed, outcomes.results[1].smoothed) << stale;
  Decoder d;
  const std::vector<Message> got = file.messages(d);
  std::vector<std::uint64_t> hand_times;
  for (const Message& m : got)
    if (m.type() == MessageType::hand) hand_times.push_back(m.t_us);
  EXPECT_EQ(hand_times, (std::vector<std::uint64_t>{outcomes.times_us[1], outcomes.times_us[4]}));
  EXPECT_NE(outcomes.times_us[1], outcomes.times_us[4]);
  ASSERT_FALSE(bodies_of<Status>(got).empty());
  EXPECT_EQ(bodies_of<Status>(got).back().frames_out, 2u);
  EXPECT_NE(printed.find("frame    1/5    0.0 fps  stale: no fresh frame"), std::string::npos) << printed;
  EXPECT_NE(printed.find("3 stale frames"), std::string::npos) << printed;
  EXPECT_NE(printed.find("\n2 frames, "), std::string::npos) << printed;
}

}  // namespace
