#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "stereo/constrained_stereo.hpp"
#include "stereo/stereo.hpp"

// Options that several commands of `stereohand` and `stereohand-lab` share.
namespace sh::app {

// The stereo core's options; config() turns them into a validated StereoConfig.
struct StereoOptions {
  int min_disp = 0;
  int num_disp = 64;
  std::string census = "9x7";
  int radius = StereoConfig{}.radius;
  float eps = StereoConfig{}.eps;
  std::string guide = StereoConfig{}.guide == GuideKind::rgb ? "rgb" : "grey";
  int threads = 1;
  bool fill_holes = true;
  int median_radius = StereoConfig{}.median_radius;
  int subsample = StereoConfig{}.subsample;

  void add(CLI::App& cmd, bool with_range);
  StereoConfig config(int width, int height) const;
};

// --alpha, --beta, --hold and --min-support: the constrained stereo's pulls, finite and >= 0.
void add_pull_options(CLI::App& cmd, ConstrainedConfig& pulls);
// --aggregation: guided (the paper's) or semiglobal, see sh::Aggregation; `name` holds
// the default and receives the choice, aggregation_named() turns it into the setting.
// The hand commands (run, eval-seg, eval-track, seg-figure) default to semiglobal.
inline constexpr const char* kHandAggregation = "semiglobal";
void add_aggregation_option(CLI::App& cmd, std::string& name);
Aggregation aggregation_named(const std::string& name);
// --edge-step, into StereoConfig::semi_global.edge_step.
void add_edge_step_option(CLI::App& cmd, int& edge_step);

// A colourised disparity PNG at `path` and the disparity x 16 (16 bit, 0 = invalid) beside it.
void write_disparity(const std::string& path, const ImageF32& disparity, const StereoConfig& config);

}  // namespace sh::app

namespace sh::app {

// Parses and runs: 0 on success, CLI11's code on a parse error, 1 on sh::Error (bad input,
// reported on stderr after `program`), 3 on any other exception.
int run_cli(CLI::App& app, int argc, char** argv, const char* program);

}  // namespace sh::app
