#pragma once
#include <CLI/CLI.hpp>

#include "image/image.hpp"
#include "input/rig.hpp"
#include "input/stereo_source.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/stereo.hpp"

namespace sh::app {

// Each adds its subcommand to the parser; the callback runs it and throws sh::Error on
// bad input.
void add_demo(CLI::App& app);
void add_stereo(CLI::App& app);
void add_eval_stereo(CLI::App& app);
void add_synth_sheet(CLI::App& app);
void add_run(CLI::App& app);
// A mask against its ground truth, pixel counts.
struct MaskAgreement {
  long tp = 0, fp = 0, fn = 0;
  void add(const sh::ImageU8& mask, const sh::ImageU8& truth) {
    for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
      const bool m = mask.pixels[i], t = truth.pixels[i];
      tp += m && t, fp += m && !t, fn += !m && t;
    }
  }
  double f1() const { return tp ? 2.0 * tp / (2.0 * tp + fp + fn) : 0.0; }
  double iou() const { return tp ? static_cast<double>(tp) / (tp + fp + fn) : 0.0; }
  double precision() const { return tp ? static_cast<double>(tp) / (tp + fp) : 0.0; }
  double recall() const { return tp ? static_cast<double>(tp) / (tp + fn) : 0.0; }
};
// The paper's training phase over up to `frames` frames of a source with a waving hand:
// background subtraction, then the skin model; the foreground's F1 against the GT masks
// where the source has them. `name` says in the error what showed no moving hand.
sh::SkinModel train_skin_model(sh::StereoSource& source, int frames, const std::string& name, double* foreground_f1);
// --alpha, --beta and --hold: the constrained stereo's pulls, finite and >= 0.
void add_pull_options(CLI::App& cmd, sh::ConstrainedConfig& pulls);
// --aggregation: guided (the paper's) or semiglobal, see sh::Aggregation; `name` holds
// the default and receives the choice, aggregation_named() turns it into the setting.
// The hand commands (run, eval-seg, eval-track, seg-figure) default to semiglobal.
inline constexpr const char* kHandAggregation = "semiglobal";
void add_aggregation_option(CLI::App& cmd, std::string& name);
// --edge-step, into StereoConfig::semi_global.edge_step.
void add_edge_step_option(CLI::App& cmd, int& edge_step);
sh::Aggregation aggregation_named(const std::string& name);
// Stereo for hands on a rig: disparities of hands from 280 mm to 1 m (at most 256).
sh::StereoConfig hand_stereo_config(const sh::StereoRig& rig, int min_disp, int num_disp, int threads,
                                    sh::Aggregation aggregation);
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
