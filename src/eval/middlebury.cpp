#include "eval/middlebury.hpp"

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "image/png_io.hpp"

namespace sh {

MiddleburyScene load_middlebury(const std::string& dir, float scale) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw Error("scene folder '" + dir + "' does not exist");
  MiddleburyScene s;
  s.name = fs::path(dir).lexically_normal().filename().string();
  if (s.name.empty()) s.name = fs::path(dir).lexically_normal().parent_path().filename().string();
  if (scale > 0) {
    s.scale = scale;
  } else if (s.name == "tsukuba") {
    s.scale = 16;
  } else if (s.name == "venus") {
    s.scale = 8;
  } else if (s.name == "teddy" || s.name == "cones") {
    s.scale = 4;
  } else {
    throw Error("no known ground-truth scale for scene '" + s.name + "': give --scale");
  }
  auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  s.left = read_png_rgb(file("left.png"));
  s.right = read_png_rgb(file("right.png"));
  s.gt = read_png_grey(file("gt.png"));
  s.nonocc = read_png_grey(file("mask_nonocc.png"));
  s.all = read_png_grey(file("mask_all.png"));
  s.disc = read_png_grey(file("mask_disc.png"));
  const std::pair<const char*, const ImageU8*> parts[] = {{"right.png", &s.right},
                                                          {"gt.png", &s.gt},
                                                          {"mask_nonocc.png", &s.nonocc},
                                                          {"mask_all.png", &s.all},
                                                          {"mask_disc.png", &s.disc}};
  for (const auto& [name, image] : parts)
    if (image->width != s.left.width || image->height != s.left.height)
      throw Error(file(name) + " is " + std::to_string(image->width) + "x" + std::to_string(image->height) +
                  " but left.png is " + std::to_string(s.left.width) + "x" + std::to_string(s.left.height));
  return s;
}

BadPixelRates bad_pixel_rates(const ImageF32& disparity, const MiddleburyScene& scene, float threshold) {
  if (disparity.width != scene.gt.width || disparity.height != scene.gt.height)
    throw Error("disparity and ground truth differ in size");
  long bad[3] = {}, total[3] = {};
  const ImageU8* masks[3] = {&scene.nonocc, &scene.all, &scene.disc};
  for (std::size_t i = 0; i < disparity.pixels.size(); ++i) {
    const bool wrong = std::abs(disparity.pixels[i] - scene.gt.pixels[i] / scene.scale) > threshold;
    for (int m = 0; m < 3; ++m)
      if (masks[m]->pixels[i] == 255) {
        ++total[m];
        bad[m] += wrong;
      }
  }
  auto pct = [&](int m) { return total[m] ? 100.0 * bad[m] / total[m] : 0.0; };
  return {pct(0), pct(1), pct(2)};
}

}  // namespace sh
