#pragma once
#include <cstdio>
#include <string>

// The host's end of the pose link, a recording played back through the device's writer
// and a command to the device: `stereohand listen`, `send` and `command`.
namespace sh::link {

struct ListenOptions {
  std::string source;  // a file, a tty, - (standard input) or udp:PORT
  int baud = 115200;
  long messages = 0;   // stop after this many (0: no limit)
  double seconds = 0;  // stop after this long (0: no limit)
};

// One JSON line per message to `out`, the totals to standard error. A tty that vanishes
// is opened again until the limits are reached. Throws sh::Error on a bad source.
void listen(const ListenOptions& options, std::FILE* out);

// The frames of a recording (as `run --link file:X` writes them) to the link `spec`, hand
// messages at the pace they were captured. Throws sh::Error on a bad recording or a link
// that takes nothing.
void send_recording(const std::string& path, const std::string& spec);

struct CommandOptions {
  std::string name;  // train, reload or status
  std::string link;  // serial:PATH[,BAUD][,rtscts] or udp:PORT
  double seconds = 5;
};

// One command frame to the device: written to its serial port, or, over UDP, sent back
// to the device once a datagram of it comes in on the port. Throws sh::Error on a link
// that carries nothing back (a file, standard output), or a device that sends nothing.
void send_command(const CommandOptions& options);

}  // namespace sh::link
