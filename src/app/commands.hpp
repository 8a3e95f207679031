#pragma once
#include <CLI/CLI.hpp>

#include "input/rig.hpp"
#include "skin/skin_model.hpp"
#include "stereo/stereo.hpp"

namespace sh::app {

// Each adds its subcommand to the parser; the callback runs it and throws sh::Error on
// bad input.
void add_demo(CLI::App& app);
void add_stereo(CLI::App& app);
void add_eval_stereo(CLI::App& app);
void add_synth_sheet(CLI::App& app);
void add_run(CLI::App& app);
// Stereo for hands on a rig: disparities of hands from 280 mm to 1 m (at most 256).
sh::StereoConfig hand_stereo_config(const sh::StereoRig& rig, int min_disp, int num_disp, int threads);
#ifdef STEREOHAND_HAVE_STB
void add_synth(CLI::App& app);
void add_eval_hand_stereo(CLI::App& app);
void add_eval_seg(CLI::App& app);
void add_seg_figure(CLI::App& app);
void add_eval_track(CLI::App& app);
void add_track_plot(CLI::App& app);
// The background's training sequence beside a sequence (images/B1Counting ->
// images/B1Training), and the paper's skin-model training on it.
std::string training_dir(const std::string& sequence_dir);
sh::SkinModel train_skin_model(const std::string& training, double* foreground_f1);
#endif

}  // namespace sh::app
