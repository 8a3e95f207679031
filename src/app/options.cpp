#include "app/options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "core/error.hpp"
#include "eval/colormap.hpp"
#include "image/png_io.hpp"

namespace sh::app {
namespace {

std::string sibling(const std::string& png, const std::string& suffix) {
  std::filesystem::path p(png);
  const std::string stem = p.extension() == ".png" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + suffix)).string();
}

}  // namespace

void write_disparity(const std::string& path, const ImageF32& d, const StereoConfig& c) {
  write_png(path, colourise_disparity(d, static_cast<float>(c.min_disparity),
                                      static_cast<float>(c.min_disparity + c.num_disparities - 1)));
  const std::string raw = sibling(path, ".x16.png");
  write_png(raw, disparity_x16(d));
  std::printf("wrote %s (colour) and %s (disparity x 16)\n", path.c_str(), raw.c_str());
}

void StereoOptions::add(CLI::App& cmd, bool with_range) {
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

StereoConfig StereoOptions::config(int width, int height) const {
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

int run_cli(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", program, e.what());
    return 3;
  }
  return 0;
}

}  // namespace sh::app
