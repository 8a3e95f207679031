// The stereo core's Middlebury scores (eval-stereo).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/options.hpp"
#include "eval/middlebury.hpp"
#include "lab/commands.hpp"
#include "stereo/stereo.hpp"

namespace sh::lab {
namespace {

// Middlebury scores are taken with the weighted-median refinement on.
constexpr int kMiddleburyMedianRadius = 5;

}  // namespace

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

}  // namespace sh::lab
