// `stereohand listen` and `stereohand send`: the host's end of the pose link, and a
// recorded stream played back through the device's writer.
#include <memory>

#include "app/commands.hpp"
#include "link/link_tools.hpp"

namespace sh::app {

void add_link_commands(CLI::App& app) {
  auto* listen_cmd = app.add_subcommand("listen", "Decode a pose link stream: one JSON object per message");
  auto l = std::make_shared<link::ListenOptions>();
  listen_cmd->add_option("source", l->source, "A file, a serial port, - (standard input) or udp:PORT")->required();
  listen_cmd->add_option("--baud", l->baud, "Baud rate of a serial port")->capture_default_str();
  listen_cmd->add_option("--messages", l->messages, "Stop after this many messages (0: never)")->capture_default_str();
  listen_cmd->add_option("--seconds", l->seconds, "Stop after this long (0: never)")->capture_default_str();
  listen_cmd->callback([l] { link::listen(*l, stdout); });

  auto* send_cmd = app.add_subcommand("send", "Play a recorded pose stream (run --link file:X) to a link");
  auto file = std::make_shared<std::string>();
  auto spec = std::make_shared<std::string>();
  send_cmd->add_option("file", *file, "The recorded stream")->required();
  send_cmd->add_option("--link", *spec, "serial:PATH[,BAUD][,rtscts], udp:HOST:PORT, file:PATH or stdout")->required();
  send_cmd->callback([file, spec] { link::send_recording(*file, *spec); });
}

}  // namespace sh::app
