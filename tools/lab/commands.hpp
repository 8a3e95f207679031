#pragma once
#include <CLI/CLI.hpp>

#include "app/options.hpp"
#include "app/stb_training.hpp"

// The `stereohand-lab` subcommands. Each adds itself to the parser; its callback runs it
// and throws sh::Error on bad input.
namespace sh::lab {

using app::add_aggregation_option;
using app::add_edge_step_option;
using app::add_pull_options;
using app::aggregation_named;
using app::kHandAggregation;
using app::StereoOptions;
using app::train_skin_model;
using app::training_dir;
using app::write_disparity;

void add_synth(CLI::App& app);
void add_synth_sheet(CLI::App& app);
void add_eval_stereo(CLI::App& app);
void add_eval_hand_stereo(CLI::App& app);
void add_eval_seg(CLI::App& app);
void add_seg_figure(CLI::App& app);
void add_eval_track(CLI::App& app);
void add_track_plot(CLI::App& app);
void add_calibrate(CLI::App& app);  // where OpenCV is found

}  // namespace sh::lab
