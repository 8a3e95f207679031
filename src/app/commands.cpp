#include "app/commands.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "eval/colormap.hpp"
#include "eval/middlebury.hpp"
#include "eval/scene.hpp"
#include "image/png_io.hpp"
#include "skin/background_gmm.hpp"
#include "stereo/stereo.hpp"

namespace sh::app {
namespace {

// Middlebury scores are taken with the weighted-median refinement on.
constexpr int kMiddleburyMedianRadius = 5;

// Stereo options shared by the subcommands; parsed into a StereoConfig.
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

  void add(CLI::App& cmd, bool with_range) {
    if (with_range) {
      cmd.add_option("--min-disp", min_disp, "Smallest disparity searched (px)")->capture_default_str();
      cmd.add_option("--num-disp", num_disp, "Number of disparities (multiple of 16, <= 256)")->capture_default_str();
    }
    cmd.add_option("--census", census, "Census window WxH (odd sides, <= 65 pixels)")->capture_default_str();
    cmd.add_option("--radius", radius, "Guided filter box radius (px)")->capture_default_str();
    cmd.add_option("--eps", eps, "Guided filter epsilon (intensity in [0, 1])")->capture_default_str();
    cmd.add_option("--guide", guide, "Guide image: grey or rgb")
        ->check(CLI::IsMember({"grey", "rgb"}))
        ->capture_default_str();
    cmd.add_option("--threads", threads, "Worker threads")->capture_default_str();
    cmd.add_flag("!--no-fill", fill_holes, "Leave occluded pixels unfilled (-1)");
    cmd.add_option("--median-radius", median_radius, "Weighted median over filled pixels, 0 = off")
        ->capture_default_str();
    cmd.add_option("--subsample", subsample, "2: fast guided filter (box sums on every second pixel)")
        ->capture_default_str();
  }

  StereoConfig config(int width, int height) const {
    StereoConfig c;
    c.width = width;
    c.height = height;
    c.min_disparity = min_disp;
    c.num_disparities = num_disp;
    const auto x = census.find('x');
    try {
      if (x == std::string::npos) throw std::invalid_argument(census);
      std::size_t used_w = 0, used_h = 0;
      c.census.width = std::stoi(census.substr(0, x), &used_w);
      c.census.height = std::stoi(census.substr(x + 1), &used_h);
      if (used_w != x || used_h != census.size() - x - 1) throw std::invalid_argument(census);
    } catch (const std::logic_error&) {
      throw Error("--census expects WxH, e.g. 9x7; got '" + census + "'");
    }
    c.radius = radius;
    c.eps = eps;
    c.guide = guide == "rgb" ? GuideKind::rgb : GuideKind::grey;
    c.threads = threads;
    c.fill_holes = fill_holes;
    c.median_radius = median_radius;
    c.subsample = subsample;
    c.validate();
    return c;
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string sibling(const std::string& png, const std::string& suffix) {
  std::filesystem::path p(png);
  const std::string stem = p.extension() == ".png" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + suffix)).string();
}

void write_disparity(const std::string& path, const ImageF32& d, const StereoConfig& c) {
  write_png(path, colourise_disparity(d, static_cast<float>(c.min_disparity),
                                      static_cast<float>(c.min_disparity + c.num_disparities - 1)));
  const std::string raw = sibling(path, ".x16.png");
  write_png(raw, disparity_x16(d));
  std::printf("wrote %s (colour) and %s (disparity x 16)\n", path.c_str(), raw.c_str());
}

}  // namespace

void add_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Run the stereo on a scene the binary generates (no input files needed)");
  auto opts = std::make_shared<StereoOptions>();
  auto out = std::make_shared<std::string>("stereohand-demo");
  auto seed = std::make_shared<unsigned>(1);
  cmd->add_option("-o,--out", *out, "Output folder for the PNGs")->capture_default_str();
  cmd->add_option("--seed", *seed, "Scene seed")->capture_default_str();
  opts->add(*cmd, false);
  cmd->callback([=] {
    const SyntheticScene scene = make_layered_scene(640, 480, *seed);
    StereoOptions o = *opts;
    o.min_disp = scene.min_disparity;
    o.num_disp = scene.num_disparities;
    const StereoConfig config = o.config(scene.left.width, scene.left.height);
    TraditionalStereo stereo(config);
    stereo.compute(scene.left, scene.right);  // warm-up
    const auto t0 = std::chrono::steady_clock::now();
    const StereoResult& r = stereo.compute(scene.left, scene.right);
    const double dt = seconds_since(t0);
    long bad = 0, total = 0;
    for (std::size_t i = 0; i < r.disparity.pixels.size(); ++i)
      if (scene.visible.pixels[i]) {
        ++total;
        bad += std::abs(r.disparity.pixels[i] - scene.disparity.pixels[i]) > 1.0f;
      }
    std::filesystem::create_directories(*out);
    write_png(*out + "/left.png", scene.left);
    write_png(*out + "/right.png", scene.right);
    write_disparity(*out + "/disparity.png", r.disparity, config);
    write_png(*out + "/ground_truth.png",
              colourise_disparity(scene.disparity, 0.0f, static_cast<float>(config.num_disparities - 1)));
    const double mde = 640.0 * 480.0 * config.num_disparities / dt / 1e6;
    std::printf("synthetic 640x480, %d disparities: %.1f ms per frame (%.0f Mde/s, %d thread%s)\n",
                config.num_disparities, dt * 1e3, mde, config.threads, config.threads > 1 ? "s" : "");
    std::printf("bad pixels (|d - gt| > 1, visible pixels): %.2f %%\n", 100.0 * bad / total);
  });
}

void add_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("stereo", "Disparity of a rectified stereo pair");
  auto opts = std::make_shared<StereoOptions>();
  auto left = std::make_shared<std::string>();
  auto right = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("LEFT", *left, "Left image (PNG)")->required();
  cmd->add_option("RIGHT", *right, "Right image (PNG)")->required();
  cmd->add_option("-o,--out", *out, "Colourised disparity PNG; OUT.x16.png gets disparity x 16")->required();
  opts->add(*cmd, true);
  cmd->callback([=] {
    const ImageU8 l = read_png_rgb(*left);
    const ImageU8 r = read_png_rgb(*right);
    if (l.width != r.width || l.height != r.height)
      throw Error("image sizes differ: " + *left + " is " + std::to_string(l.width) + "x" + std::to_string(l.height) +
                  ", " + *right + " is " + std::to_string(r.width) + "x" + std::to_string(r.height));
    const StereoConfig config = opts->config(l.width, l.height);
    TraditionalStereo stereo(config);
    const auto t0 = std::chrono::steady_clock::now();
    const StereoResult& res = stereo.compute(l, r);
    std::printf("%dx%d, disparities [%d, %d): %.1f ms\n", l.width, l.height, config.min_disparity,
                config.min_disparity + config.num_disparities, seconds_since(t0) * 1e3);
    write_disparity(*out, res.disparity, config);
  });
}

void add_eval_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-stereo", "Middlebury bad-pixel rates of a scene folder");
  auto opts = std::make_shared<StereoOptions>();
  auto dir = std::make_shared<std::string>();
  auto scale = std::make_shared<float>(0.0f);
  auto save = std::make_shared<std::string>();
  auto num = std::make_shared<int>(0);
  cmd->add_option("SCENE_DIR", *dir, "Folder with left/right/gt/mask_*.png")->required();
  cmd->add_option("--scale", *scale, "Ground-truth scale (default: from the scene name)");
  cmd->add_option("--min-disp", opts->min_disp, "Smallest disparity searched (px)")->capture_default_str();
  cmd->add_option("--num-disp", *num, "Number of disparities (default: cover the gt range)");
  cmd->add_option("--save", *save, "Also write the disparity PNGs here");
  opts->median_radius = kMiddleburyMedianRadius;
  opts->add(*cmd, false);
  cmd->callback([=] {
    const MiddleburyScene scene = load_middlebury(*dir, *scale);
    StereoOptions o = *opts;
    // Default: the ground truth's range, rounded up to a multiple of 16.
    o.num_disp = *num > 0 ? *num : std::max(16, (static_cast<int>(255.0f / scene.scale) + 1 + 15) / 16 * 16);
    const StereoConfig config = o.config(scene.left.width, scene.left.height);
    TraditionalStereo stereo(config);
    const StereoResult& r = stereo.compute(scene.left, scene.right);
    const BadPixelRates bad = bad_pixel_rates(r.disparity, scene);
    if (!save->empty()) {
      std::filesystem::create_directories(*save);
      write_disparity(*save + "/" + scene.name + ".png", r.disparity, config);
    }
    std::printf("%s: %dx%d, disparities [%d, %d), census %dx%d, radius %d, eps %g, %s guide\n", scene.name.c_str(),
                scene.left.width, scene.left.height, config.min_disparity,
                config.min_disparity + config.num_disparities, config.census.width, config.census.height, config.radius,
                static_cast<double>(config.eps), config.guide == GuideKind::rgb ? "rgb" : "grey");
    std::printf("nonocc=%.2f all=%.2f disc=%.2f\n", bad.nonocc, bad.all, bad.disc);
  });
}

void add_pull_options(CLI::App& cmd, ConstrainedConfig& pulls) {
  const CLI::Validator finite_non_negative(
      [](const std::string& text) {
        char* end = nullptr;
        const float v = std::strtof(text.c_str(), &end);
        const bool whole = !text.empty() && *end == '\0';
        return whole && std::isfinite(v) && v >= 0 ? std::string() : "must be a finite number >= 0, got '" + text + "'";
      },
      "FLOAT >= 0");
  cmd.add_option("--alpha", pulls.alpha, "Constrained stereo only: pull of an occluded pixel towards D^N (bits per px)")
      ->check(finite_non_negative)
      ->capture_default_str();
  cmd.add_option("--beta", pulls.beta,
                 "Constrained stereo only: pull of an unstable pixel towards D^N, or its own winner within the "
                 "hand's depth (bits per px)")
      ->check(finite_non_negative)
      ->capture_default_str();
  cmd.add_option("--hold", pulls.hold,
                 "Constrained stereo only: pull holding a consistent pixel within the hand's depth at its own "
                 "winner (bits per px; 0: the paper's, no pull)")
      ->check(finite_non_negative)
      ->capture_default_str();
  cmd.add_option("--min-support", pulls.min_support,
                 "Constrained stereo only: an occluded pixel whose D^N draws on less than this share of the "
                 "median consistent pixel's support is no hand (0: off, as in the paper)")
      ->check(finite_non_negative)
      ->capture_default_str();
}

void add_aggregation_option(CLI::App& cmd, std::string& name) {
  cmd.add_option("--aggregation", name,
                 "guided (the paper's) or semiglobal (in place of the guided filter in the traditional pass and "
                 "the constrained stereo's last pass; not the paper's, but nearer the hand's depth)")
      ->check(CLI::IsMember({"guided", "semiglobal"}))
      ->capture_default_str();
}

void add_edge_step_option(CLI::App& cmd, int& edge_step) {
  cmd.add_option("--edge-step", edge_step,
                 "Semi-global only: the constrained stereo's last pass lowers P2 where the colour image changes "
                 "by more than this many grey levels (0: off)")
      ->check(CLI::Range(0, 255))
      ->capture_default_str();
}

Aggregation aggregation_named(const std::string& name) {
  return name == "semiglobal" ? Aggregation::semiglobal : Aggregation::guided;
}

SkinModel train_skin_model(StereoSource& source, int frames, const std::string& name, double* foreground_f1) {
  BackgroundGmm gmm(source.width(), source.height());
  SkinTrainer trainer;
  ImageU8 foreground(source.width(), source.height());
  MaskAgreement agreement;
  for (int n = 0; n < frames; ++n) {
    const StereoFrame* f = source.next();
    if (!f) break;
    gmm.apply(f->left, foreground);
    if (gmm.frames_seen() <= 1) continue;  // the first frame is all new
    trainer.add(f->left, foreground);
    if (f->has_mask) agreement.add(foreground, f->mask);
  }
  if (trainer.hand_pixels() == 0) throw Error(name + " shows no moving hand");
  if (foreground_f1) *foreground_f1 = agreement.f1();
  return trainer.model();
}

}  // namespace sh::app
