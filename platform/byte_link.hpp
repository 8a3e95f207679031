#pragma once
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

// Byte streams in and out of the device: serial ports (UART, USB CDC-ACM), UDP, files.
// The OS code lives behind these two interfaces, so everything above them is tested on a PC.
namespace sh::platform {

// dropped: the device took nothing within the timeout, or nobody listens (UDP).
enum class WriteResult { written, dropped, failed };

// Where the device's bytes go. open() throws sh::Error naming the device and the reason;
// a failed write means the device is gone (cable out, port closed, disk full): close and
// open again.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void open() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  // All of `bytes`, waiting at most `timeout` for the device to take them.
  virtual WriteResult write(std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout) = 0;
  virtual const std::string& name() const = 0;
  // Whether the peer's bytes come back this way (a serial port, the UDP peer), and what has
  // come, without waiting: 0 bytes when nothing has.
  virtual bool reads() const { return false; }
  virtual std::size_t read(std::span<std::uint8_t> /*into*/) { return 0; }
};

// Where a receiver's bytes come from. read() gives 0 bytes when `timeout` passed with
// nothing, nullopt at the end (end of file, device gone).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::optional<std::size_t> read(std::span<std::uint8_t> into, std::chrono::milliseconds timeout) = 0;
  virtual bool reopens() const { return false; }  // a device that may come back
  virtual void open() = 0;
};

// A --link spec's parts: serial:PATH[,BAUD][,rtscts] (115200 unless given), udp:HOST:PORT,
// file:PATH or stdout.
struct LinkSpec {
  std::string kind;  // serial, udp, file or stdout
  std::string path;  // serial: the port; file: the file
  std::string host;
  int port = 0;
  int baud = 115200;
  bool rtscts = false;
};
// Throws sh::Error naming what is wrong with `spec`.
LinkSpec parse_link_spec(std::string_view spec);
// The sink `spec` names, not opened yet; throws as parse_link_spec.
std::unique_ptr<ByteSink> make_sink(std::string_view spec);
// listen: PATH (a file, or a tty at `baud`), - (standard input) or udp:PORT.
std::unique_ptr<ByteSource> make_source(std::string_view spec, int baud);
// Waits on `spec`, udp:PORT (where a device sends), for a datagram, at most `timeout`, and
// sends `bytes` back to where it came from. Returns that address; throws sh::Error when
// nothing came.
std::string reply_udp(std::string_view spec, std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout);

}  // namespace sh::platform
