#pragma once
#include <CLI/CLI.hpp>

// The `stereohand` subcommands. Each adds itself to the parser; its callback runs it and
// throws sh::Error on bad input.
namespace sh::app {

void add_run(CLI::App& app);
void add_train(CLI::App& app);
void add_demo(CLI::App& app);
void add_stereo(CLI::App& app);
void add_link_commands(CLI::App& app);  // listen, send, command
void add_cameras(CLI::App& app);

}  // namespace sh::app
