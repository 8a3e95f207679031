#include "platform/byte_link.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "core/error.hpp"
#include "platform/serial_port.hpp"

namespace sh::platform {
namespace {

constexpr const char* kSinkForms = "serial:PATH[,BAUD][,rtscts], udp:HOST:PORT, file:PATH or stdout";

[[noreturn]] void fail(const std::string& name, const char* what) {
  throw Error(name + ": " + what + ": " + std::strerror(errno));
}

int parse_int(std::string_view text, int lo, int hi, const std::string& what) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size() || v < lo || v > hi)
    throw Error(what + " '" + std::string(text) + "' is not a number from " + std::to_string(lo) + " to " +
                std::to_string(hi));
  return v;
}

bool poll_fd(int fd, short events, std::chrono::milliseconds timeout, short& revents) {
  pollfd p{fd, events, 0};
  int r;
  do r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  while (r < 0 && errno == EINTR);
  revents = r > 0 ? p.revents : 0;
  return r > 0;
}

// Writes to a file descriptor without blocking; the subclasses open it.
class FdSink : public ByteSink {
 public:
  explicit FdSink(std::string name) : name_(std::move(name)) {}
  ~FdSink() override { FdSink::close(); }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool is_open() const override { return fd_ >= 0; }
  const std::string& name() const override { return name_; }
  bool reads() const override { return reads_; }
  // An error (a refused datagram, a port going away) is the write's to report.
  std::size_t read(std::span<std::uint8_t> into) override {
    if (!reads_ || fd_ < 0) return 0;
    ssize_t n;
    do n = ::read(fd_, into.data(), into.size());
    while (n < 0 && errno == EINTR);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }

  WriteResult write(std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!bytes.empty()) {
      // Waiting first keeps a blocking descriptor (standard output) from blocking.
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      short revents = 0;
      if (left.count() <= 0 || !poll_fd(fd_, POLLOUT, left, revents)) return WriteResult::dropped;
      // A UDP socket reports an earlier datagram's refusal as an error: the write says it.
      if (revents & (POLLHUP | POLLNVAL) || (revents & POLLERR && !datagrams_)) return WriteResult::failed;
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n > 0)
        bytes = bytes.subspan(static_cast<std::size_t>(n));
      else if (n < 0 && (errno == EINTR || errno == EAGAIN))
        continue;
      else
        return datagrams_ && errno == ECONNREFUSED ? WriteResult::dropped : WriteResult::failed;
    }
    return WriteResult::written;
  }

 protected:
  bool datagrams_ = false;  // UDP: nobody listening is a lost datagram, not a broken link
  bool reads_ = false;      // the peer's bytes come back (serial, UDP)
  std::string name_;
  int fd_ = -1;
};

class SerialSink final : public FdSink {
 public:
  SerialSink(std::string path, int baud, bool rtscts)
      : FdSink("serial " + path), path_(std::move(path)), baud_(baud), rtscts_(rtscts) {
    reads_ = true;
  }
  void open() override {
    fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) fail(name_, "open");
    try {
      configure_serial(fd_, path_, baud_, rtscts_);
    } catch (...) {
      close();
      throw;
    }
  }

 private:
  std::string path_;
  int baud_;
  bool rtscts_;
};

class FileSink final : public FdSink {
 public:
  explicit FileSink(std::string path) : FdSink("file " + path), path_(std::move(path)) {}
  void open() override {
    // Truncated at the first open only: after a failure the stream goes on.
    const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (opened_ ? O_APPEND : O_TRUNC);
    fd_ = ::open(path_.c_str(), flags, 0644);
    if (fd_ < 0) fail(name_, "open");
    opened_ = true;
  }

 private:
  std::string path_;
  bool opened_ = false;
};

class StdoutSink final : public FdSink {
 public:
  StdoutSink() : FdSink("stdout") {}
  void open() override {
    fd_ = ::dup(STDOUT_FILENO);
    if (fd_ < 0) fail(name_, "dup");
  }
};

// One datagram per write, to a connected UDP socket.
class UdpSink final : public FdSink {
 public:
  UdpSink(std::string host, std::string port)
      : FdSink("udp " + host + ":" + port), host_(std::move(host)), port_(std::move(port)) {
    datagrams_ = true;
    reads_ = true;  // connected: only the peer's datagrams come in
  }
  void open() override {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (const int e = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &found); e != 0)
      throw Error(name_ + ": " + ::gai_strerror(e));
    // IPv4 where the name has it: `listen udp:PORT` binds IPv4, and localhost may list ::1 first.
    const addrinfo* a = found;
    for (const addrinfo* i = found; i; i = i->ai_next)
      if (i->ai_family == AF_INET) {
        a = i;
        break;
      }
    fd_ = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    const bool connected = fd_ >= 0 && ::connect(fd_, a->ai_addr, a->ai_addrlen) == 0;
    const int error = errno;
    ::freeaddrinfo(found);
    if (!connected) {
      close();
      errno = error;
      fail(name_, "connect");
    }
  }

 private:
  std::string host_, port_;
};

class FdSource : public ByteSource {
 public:
  std::optional<std::size_t> read(std::span<std::uint8_t> into, std::chrono::milliseconds timeout) override {
    short revents = 0;
    if (!poll_fd(fd_, POLLIN, timeout, revents)) return 0;
    ssize_t n;
    do n = ::read(fd_, into.data(), into.size());
    while (n < 0 && errno == EINTR);
    if ((n < 0 && errno == EAGAIN) || (n == 0 && datagrams_)) return 0;
    if (n <= 0) return std::nullopt;
    return static_cast<std::size_t>(n);
  }
  ~FdSource() override {
    if (fd_ > STDERR_FILENO) ::close(fd_);
  }

 protected:
  void reset(int fd) {
    if (fd_ > STDERR_FILENO) ::close(fd_);
    fd_ = fd;
  }
  int fd_ = -1;
  bool datagrams_ = false;  // an empty datagram is not the end
};

// A file, standard input, or a tty (which may vanish and come back).
class PathSource final : public FdSource {
 public:
  PathSource(std::string path, int baud) : path_(std::move(path)), baud_(baud) {}
  void open() override {
    if (path_ == "-") return reset(STDIN_FILENO);
    const int fd = ::open(path_.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) fail(path_, "open");
    reset(fd);
    if (::isatty(fd)) {
      tty_ = true;
      configure_serial(fd, path_, baud_, false);
    }
  }
  bool reopens() const override { return tty_; }

 private:
  std::string path_;
  int baud_;
  bool tty_ = false;
};

class UdpSource final : public FdSource {
 public:
  explicit UdpSource(std::string port) : port_(std::move(port)) { datagrams_ = true; }
  int fd() const { return fd_; }
  void open() override {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_PASSIVE;
    addrinfo* found = nullptr;
    if (const int e = ::getaddrinfo(nullptr, port_.c_str(), &hints, &found); e != 0)
      throw Error("udp:" + port_ + ": " + ::gai_strerror(e));
    const int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
    const bool bound = fd >= 0 && ::bind(fd, found->ai_addr, found->ai_addrlen) == 0;
    const int error = errno;
    ::freeaddrinfo(found);
    if (!bound) {
      if (fd >= 0) ::close(fd);
      errno = error;
      fail("udp:" + port_, "bind");
    }
    reset(fd);
  }

 private:
  std::string port_;
};

// The sender's numeric address, HOST:PORT.
std::string address_name(const sockaddr_storage& from, socklen_t size) {
  char host[NI_MAXHOST], port[NI_MAXSERV];
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&from), size, host, sizeof host, port, sizeof port,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return "?";
  return std::string(host) + ":" + port;
}

}  // namespace

std::string reply_udp(std::string_view spec, std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout) {
  const std::string name(spec);
  const std::string port = name.substr(name.find(':') + 1);
  parse_int(port, 1, 65535, "UDP port");
  UdpSource source(port);
  source.open();
  short revents = 0;
  if (!poll_fd(source.fd(), POLLIN, timeout, revents))
    throw Error(name + ": no device sent anything in " + std::to_string(timeout.count()) +
                " ms (is one running with --link udp:THIS_HOST:" + port + "?)");
  std::uint8_t datagram[2048];
  sockaddr_storage from{};
  socklen_t size = sizeof from;
  if (::recvfrom(source.fd(), datagram, sizeof datagram, 0, reinterpret_cast<sockaddr*>(&from), &size) < 0)
    fail(name, "recvfrom");
  if (::sendto(source.fd(), bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&from), size) < 0)
    fail(name, "sendto");
  return address_name(from, size);
}

LinkSpec parse_link_spec(std::string_view spec) {
  LinkSpec link;
  if (spec == "stdout") {
    link.kind = spec;
    return link;
  }
  const auto colon = spec.find(':');
  link.kind = spec.substr(0, colon);
  const std::string_view rest = colon == std::string_view::npos ? "" : spec.substr(colon + 1);
  if (rest.empty()) throw Error("--link '" + std::string(spec) + "': expected " + kSinkForms);
  if (link.kind == "file") {
    link.path = rest;
    return link;
  }
  if (link.kind == "udp") {
    const auto last = rest.rfind(':');
    if (last == std::string_view::npos || last == 0)
      throw Error("--link '" + std::string(spec) + "': expected udp:HOST:PORT");
    link.host = rest.substr(0, last);
    link.port = parse_int(rest.substr(last + 1), 1, 65535, "--link UDP port");
    return link;
  }
  if (link.kind == "serial") {
    const auto comma = rest.find(',');
    link.path = rest.substr(0, comma);
    for (std::string_view opts = comma == std::string_view::npos ? "" : rest.substr(comma + 1); !opts.empty();) {
      const auto next = opts.find(',');
      const std::string_view opt = opts.substr(0, next);
      if (opt == "rtscts")
        link.rtscts = true;
      else
        link.baud = parse_int(opt, 50, 16000000, "--link baud rate");
      opts = next == std::string_view::npos ? "" : opts.substr(next + 1);
    }
    if (link.path.empty()) throw Error("--link '" + std::string(spec) + "': no serial port path");
    return link;
  }
  throw Error("--link '" + std::string(spec) + "': unknown kind '" + link.kind + "', expected " + kSinkForms);
}

std::unique_ptr<ByteSink> make_sink(std::string_view spec) {
  const LinkSpec link = parse_link_spec(spec);
  if (link.kind == "stdout") return std::make_unique<StdoutSink>();
  if (link.kind == "file") return std::make_unique<FileSink>(link.path);
  if (link.kind == "udp") return std::make_unique<UdpSink>(link.host, std::to_string(link.port));
  return std::make_unique<SerialSink>(link.path, link.baud, link.rtscts);
}

std::unique_ptr<ByteSource> make_source(std::string_view spec, int baud) {
  if (spec.starts_with("udp:")) {
    const std::string port(spec.substr(4));
    parse_int(port, 1, 65535, "UDP port");
    return std::make_unique<UdpSource>(port);
  }
  if (spec.empty()) throw Error("no source to listen to");
  return std::make_unique<PathSource>(std::string(spec), baud);
}

}  // namespace sh::platform
