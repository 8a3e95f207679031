// The stereo core on its own: a rectified pair from files (stereo) or a scene the binary
// generates (demo).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "app/options.hpp"
#include "core/error.hpp"
#include "eval/colormap.hpp"
#include "eval/scene.hpp"
#include "image/png_io.hpp"
#include "stereo/stereo.hpp"

namespace sh::app {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

}  // namespace sh::app
