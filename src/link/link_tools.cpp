// `listen` and `send`: see link_tools.hpp.
#include "link/link_tools.hpp"

#include <chrono>
#include <fstream>
#include <iterator>
#include <memory>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "link/decoder.hpp"
#include "link/json.hpp"
#include "link/link_writer.hpp"

namespace sh::link {
namespace {

using namespace std::chrono_literals;

// Opens `source`, trying again for a tty that is not there (yet) until `deadline`.
void open_source(platform::ByteSource& source, const std::string& name, bool retry,
                 std::chrono::steady_clock::time_point deadline) {
  while (true) {
    try {
      source.open();
      return;
    } catch (const Error&) {
      if (!retry || std::chrono::steady_clock::now() >= deadline) throw;
      std::fprintf(stderr, "listen: %s is gone; opening it again\n", name.c_str());
      std::this_thread::sleep_for(500ms);
    }
  }
}

}  // namespace

void listen(const ListenOptions& o, std::FILE* out) {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = o.seconds > 0 ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                    std::chrono::duration<double>(o.seconds))
                                      : std::chrono::steady_clock::time_point::max();
  std::unique_ptr<platform::ByteSource> source = platform::make_source(o.source, o.baud);
  open_source(*source, o.source, false, deadline);
  std::fprintf(stderr, "listen: %s open\n", o.source.c_str());
  Decoder decoder;
  long printed = 0;
  std::vector<std::uint8_t> buffer(4096);
  while ((o.messages == 0 || printed < o.messages) && std::chrono::steady_clock::now() < deadline) {
    const std::optional<std::size_t> n = source->read(buffer, 200ms);
    if (!n) {
      if (!source->reopens()) break;
      open_source(*source, o.source, true, deadline);
      continue;
    }
    decoder.feed({buffer.data(), *n}, [&](const Message& m, int gap) {
      if (o.messages != 0 && printed >= o.messages) return;
      write_json(out, m, gap, decoder.counts());
      ++printed;
    });
    std::fflush(out);
  }
  const DecoderCounts& c = decoder.counts();
  std::fprintf(stderr, "listen: %llu messages, %llu CRC errors, %llu malformed, %llu skipped, %llu missing\n",
               static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.crc_errors),
               static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(c.skipped),
               static_cast<unsigned long long>(c.gaps));
}

namespace {

// The frames of a recorded stream, as they were on the wire, with their messages.
struct Recorded {
  Frame frame;
  Message message;
};

std::vector<Recorded> read_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("send: cannot open " + path);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  std::vector<Recorded> frames;
  Decoder decoder;
  std::size_t begin = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] != 0) continue;
    const std::span<const std::uint8_t> wire(bytes.data() + begin, i + 1 - begin);
    begin = i + 1;
    decoder.feed(wire, [&](const Message& m, int) {
      Recorded& r = frames.emplace_back();
      std::copy(wire.begin(), wire.end(), r.frame.bytes.begin());
      r.frame.size = wire.size();
      r.message = m;
    });
  }
  const DecoderCounts& c = decoder.counts();
  if (c.crc_errors + c.malformed > 0)
    throw Error("send: " + path + " holds " + std::to_string(c.crc_errors + c.malformed) + " damaged frames");
  if (frames.empty()) throw Error("send: " + path + " holds no pose link frames");
  return frames;
}

}  // namespace

// Hand messages go at the pace they were captured at (at most a second apart); the others
// with the hand that follows them.
void send_recording(const std::string& path, const std::string& link_spec) {
  const std::vector<Recorded> frames = read_recording(path);
  LinkWriter writer(platform::make_sink(link_spec));
  std::optional<std::uint64_t> last_hand;
  auto next = std::chrono::steady_clock::now();
  for (const Recorded& r : frames) {
    if (r.message.type() == MessageType::hand) {
      if (last_hand && r.message.t_us > *last_hand)
        next += std::chrono::microseconds(std::min<std::uint64_t>(r.message.t_us - *last_hand, 1000000));
      last_hand = r.message.t_us;
      std::this_thread::sleep_until(next);
    }
    writer.push(r.frame);
  }
  const bool sent = writer.flush(5s);
  std::fprintf(stderr, "send: %zu frames to %s, %u dropped, %u failures\n", frames.size(), writer.name().c_str(),
               writer.dropped(), writer.failures());
  if (!sent || writer.dropped() == frames.size())
    throw Error("send: " + writer.name() + " did not take the frames: " + writer.last_error());
}

namespace {

Frame command_frame(CommandCode code) {
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  Frame f;
  encode({0, static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(now).count()),
          Command{code}},
         f);
  return f;
}

}  // namespace

void send_command(const CommandOptions& o) {
  const std::optional<CommandCode> code = command_named(o.name);
  if (!code) throw Error("command: unknown command '" + o.name + "', expected train, reload or status");
  const Frame frame = command_frame(*code);
  if (o.link.starts_with("udp:") && o.link.find(':', 4) == std::string::npos) {
    const auto wait = std::chrono::milliseconds(static_cast<long>(o.seconds * 1000));
    const std::string device = platform::reply_udp(o.link, frame.wire(), wait);
    std::fprintf(stderr, "command: %s sent to %s\n", o.name.c_str(), device.c_str());
    return;
  }
  const platform::LinkSpec spec = platform::parse_link_spec(o.link);
  if (spec.kind == "udp")
    throw Error("command: --link " + o.link + ": over UDP the device is answered from the port it sends to: udp:PORT");
  if (spec.kind != "serial")
    throw Error("command: --link " + o.link +
                " carries nothing back to a device; expected serial:PATH[,BAUD][,rtscts] or udp:PORT");
  std::unique_ptr<platform::ByteSink> port = platform::make_sink(o.link);
  port->open();
  // A delimiter first ends whatever partial frame the device holds.
  static constexpr std::uint8_t delimiter[1] = {0};
  if (port->write(delimiter, 1s) != platform::WriteResult::written ||
      port->write(frame.wire(), 1s) != platform::WriteResult::written)
    throw Error("command: " + port->name() + " did not take the command");
  std::fprintf(stderr, "command: %s sent to %s\n", o.name.c_str(), port->name().c_str());
}

}  // namespace sh::link
