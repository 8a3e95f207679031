// `stereohand listen`, `send` and `command`: the host's end of the pose link, a recorded
// stream played back through the device's writer, and a command to the device.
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

  auto* command_cmd = app.add_subcommand("command", "Send the device a command over its link (docs/protocol.md)");
  auto c = std::make_shared<link::CommandOptions>();
  command_cmd->add_option("name", c->name, "train, reload or status")
      ->required()
      ->check(CLI::IsMember({"train", "reload", "status"}));
  command_cmd
      ->add_option("--link", c->link,
                   "serial:PATH[,BAUD][,rtscts], or udp:PORT: the port the device sends to (run --link "
                   "udp:THIS_HOST:PORT), answered from it")
      ->required();
  command_cmd->add_option("--seconds", c->seconds, "UDP: how long to wait for the device to send")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  command_cmd->callback([c] { link::send_command(*c); });
}

}  // namespace sh::app
