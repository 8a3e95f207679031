#pragma once
#include <CLI/CLI.hpp>

namespace sh::app {

// Each adds its subcommand to the parser; the callback runs it and throws sh::Error on
// bad input.
void add_demo(CLI::App& app);
void add_stereo(CLI::App& app);
void add_eval_stereo(CLI::App& app);
void add_synth_sheet(CLI::App& app);
#ifdef STEREOHAND_HAVE_STB
void add_synth(CLI::App& app);
void add_eval_hand_stereo(CLI::App& app);
void add_eval_seg(CLI::App& app);
#endif

}  // namespace sh::app
