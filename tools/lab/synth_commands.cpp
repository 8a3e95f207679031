// Emulated input: writing synthetic STB-layout sequences, their contact sheet, and the
// stereo core's accuracy on hand regions.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "app/synth_args.hpp"
#include "core/error.hpp"
#include "core/thread_pool.hpp"
#include "eval/colormap.hpp"
#include "image/contact_sheet.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"
#include "lab/commands.hpp"
#include "lab/progress.hpp"
#include "stereo/hand_stereo.hpp"
#include "stereo/stereo.hpp"
#include "synth/synth_source.hpp"
#include "synth/write_sequence.hpp"

namespace sh::lab {
namespace {

using namespace sh::synth;
using app::SynthArgs;

// Depth as colour over the hand range (near = red), 0 = no reading = black.
ImageU8 colour_depth(const ImageU16& depth) {
  ImageF32 d(depth.width, depth.height);
  for (std::size_t i = 0; i < d.pixels.size(); ++i) d.pixels[i] = depth.pixels[i] ? 1.0f / depth.pixels[i] : -1.0f;
  return colourise_disparity(d, 1.0f / 2500.0f, 1.0f / 300.0f);
}

// Median of the valid disparities in a (2r+1)^2 window; -1 if none.
float window_median(const ImageF32& d, int cx, int cy, int r) {
  float values[121];
  int n = 0;
  for (int y = std::max(0, cy - r); y <= std::min(d.height - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(d.width - 1, cx + r); ++x)
      if (d.at(x, y) >= 0) values[n++] = d.at(x, y);
  if (n == 0) return -1;
  std::nth_element(values, values + n / 2, values + n);
  return values[n / 2];
}

}  // namespace

void add_synth(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Write synthetic stereo hand sequences in the STB layout, with ground truth");
  auto args = std::make_shared<SynthArgs>();
  auto out = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto no_training = std::make_shared<bool>(false);
  auto training_frames = std::make_shared<int>(SynthOptions{}.training_frames);
  args->add(*cmd);
  cmd->add_option("--training-frames", *training_frames, "Length of the training sequence")->capture_default_str();
  cmd->add_option("-o,--out", *out, "Output root (images/, labels/)")->required();
  cmd->add_option("--threads", *threads, "Frames rendered at once")->capture_default_str();
  cmd->add_flag("--no-training", *no_training, "Skip the skin-model training sequence (images/<B>Training)");
  cmd->callback([=] {
    SynthOptions base = args->base();
    base.training_frames = *training_frames;
    base.validate();
    if (*threads < 1 || *threads > 64) throw Error("--threads must lie in 1..64");
    ThreadPool pool(*threads);
    for (const Background b : args->background_list()) {
      std::vector<SynthOptions> jobs;
      for (const Motion m : args->motion_list()) {
        SynthOptions o = base;
        o.background = b;
        o.motion = m;
        jobs.push_back(o);
      }
      if (!*no_training) jobs.push_back(jobs.front().training());
      for (const SynthOptions& o : jobs) {
        ProgressBar bar(o.sequence_name(), o.frames);
        write_sequence(o, *out, pool, [&](int done) { bar.update(done); });
        std::printf("wrote %s: %d frames in %.1f s (%.1f frames/s) to %s/images/%s\n", o.sequence_name().c_str(),
                    o.frames, bar.seconds(), o.frames / bar.seconds(), out->c_str(), o.sequence_name().c_str());
      }
    }
  });
}

void add_synth_sheet(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth-sheet",
                                 "Contact sheet of the synthetic backgrounds: left, right, active depth, GT mask");
  auto args = std::make_shared<SynthArgs>();
  auto out = std::make_shared<std::string>();
  auto frame = std::make_shared<int>(45);
  args->backgrounds = "all";
  args->add(*cmd);
  cmd->add_option("-o,--out", *out, "PNG to write")->required();
  cmd->add_option("--frame", *frame, "Frame of each sequence to show")->capture_default_str();
  cmd->callback([=] {
    SynthOptions base = args->base();
    if (*frame < 0) throw Error("--frame must not be negative");
    base.frames = *frame + 1;
    const std::vector<Background> list = args->background_list();
    const int tw = base.rig.width / 2, th = base.rig.height / 2;
    ImageU8 sheet(4 * tw, static_cast<int>(list.size()) * th, 3);
    for (std::size_t row = 0; row < list.size(); ++row) {
      SynthOptions o = base;
      o.background = list[row];
      o.motion = args->motion_list().front();
      const SynthSequence sequence(o);
      Renderer renderer(o.rig, o.render);
      RenderedFrame f = make_rendered_frame(o.rig);
      sequence.render(*frame, renderer, f);
      const int y0 = static_cast<int>(row) * th;
      paste(sheet, half_size(f.left), 0, y0);
      paste(sheet, half_size(f.right), tw, y0);
      paste(sheet, half_size(colour_depth(f.depth_mm)), 2 * tw, y0);
      paste(sheet, half_size(grey_to_rgb(f.mask)), 3 * tw, y0);
    }
    write_png(*out, sheet);
    std::printf("wrote %s: rows %s, columns left | right | active depth | GT mask\n", out->c_str(),
                args->backgrounds.c_str());
  });
}

void add_eval_hand_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-hand-stereo",
                                 "Stereo accuracy on the hand of an STB-layout sequence (real or synthetic)");
  auto dir = std::make_shared<std::string>();
  auto frames = std::make_shared<int>(0);
  auto step = std::make_shared<int>(1);
  auto min_disp = std::make_shared<int>(-1);
  auto num_disp = std::make_shared<int>(0);
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  cmd->add_option("SEQ_DIR", *dir, "ROOT/images/SEQ")->required();
  cmd->add_option("--frames", *frames, "Frames to evaluate (0 = all available)");
  cmd->add_option("--step", *step, "Evaluate every step-th frame")->capture_default_str();
  cmd->add_option("--min-disp", *min_disp, "Smallest disparity (default: hands up to 1 m)");
  cmd->add_option("--num-disp", *num_disp, "Disparities searched (default: hands down to 280 mm, <= 256)");
  cmd->add_option("--threads", *threads, "Stereo worker threads")->capture_default_str();
  cmd->callback([=] {
    if (*step < 1) throw Error("--step must be at least 1");
    StbReplay replay(*dir);
    const StereoRig& rig = replay.rig();
    // The paper's traditional stereo: the stereo core's figure on the synthetic hands.
    const StereoConfig config = hand_stereo_config(rig, *min_disp, *num_disp, *threads, Aggregation::guided);
    TraditionalStereo stereo(config);
    const int limit = *frames > 0 ? std::min(*frames, replay.frames()) : replay.frames();
    double abs_sum = 0;
    long pixels = 0, bad = 0, evaluated = 0;
    std::vector<float> joint_errors;
    for (int n = 0; n < limit; ++n) {
      const StereoFrame* f = replay.next();
      if (!f) break;
      if (n % *step) continue;
      const StereoResult& r = stereo.compute(f->left, f->right);
      ++evaluated;
      if (f->has_mask && f->has_disparity)
        for (std::size_t i = 0; i < f->mask.pixels.size(); ++i) {
          if (!f->mask.pixels[i]) continue;
          const float e = std::abs(r.disparity.pixels[i] - f->disparity.pixels[i]);
          abs_sum += e;
          ++pixels;
          bad += e > 1.0f;
        }
      // The same measure on real and synthetic data: disparity at each labelled joint.
      for (const auto& j : f->joints) {
        const int u = static_cast<int>(std::lround(rig.fx * j[0] / j[2] + rig.cx));
        const int v = static_cast<int>(std::lround(rig.fy * j[1] / j[2] + rig.cy));
        if (u < 0 || v < 0 || u >= f->left.width || v >= f->left.height) continue;
        const float d = window_median(r.disparity, u, v, 2);
        if (d < 0) continue;
        joint_errors.push_back(std::abs(d - rig.disparity(j[2])));
      }
    }
    // Joint labels sit inside the finger: the surface is nearer by its radius, so a few
    // pixels of error are expected there; gross errors (> 10 px) are matching failures.
    std::sort(joint_errors.begin(), joint_errors.end());
    const double joint_median = joint_errors.empty() ? NAN : joint_errors[joint_errors.size() / 2];
    const double gross =
        joint_errors.empty()
            ? NAN
            : 100.0 * (joint_errors.end() - std::upper_bound(joint_errors.begin(), joint_errors.end(), 10.0f)) /
                  joint_errors.size();
    std::printf("%s: %ld frames, disparities [%d, %d)\n", dir->c_str(), evaluated, config.min_disparity,
                config.min_disparity + config.num_disparities);
    if (pixels)
      std::printf("hand_mae_px=%.3f hand_bad1=%.2f joint_median_px=%.3f joint_gross=%.2f\n", abs_sum / pixels,
                  100.0 * bad / pixels, joint_median, gross);
    else
      std::printf("hand_mae_px=n/a hand_bad1=n/a joint_median_px=%.3f joint_gross=%.2f\n", joint_median, gross);
  });
}

}  // namespace sh::lab
