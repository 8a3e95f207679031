#include "synth/write_sequence.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <vector>

#include "core/error.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"

namespace sh::synth {

void write_sequence(const SynthOptions& options, const std::string& root, ThreadPool& pool,
                    const std::function<void(int done)>& progress) {
  namespace fs = std::filesystem;
  const SynthSequence sequence(options);
  const std::string name = options.sequence_name();
  const fs::path images = fs::path(root) / "images" / name, labels = fs::path(root) / "labels";
  std::error_code ec;
  fs::create_directories(images, ec);
  fs::create_directories(labels, ec);
  if (!fs::is_directory(images) || !fs::is_directory(labels))
    throw Error("cannot create the output folders under '" + root + "'");
  std::ofstream(images / "rig.txt") << to_text(options.rig);

  struct Worker {
    Renderer renderer;
    RenderedFrame frame;
    ImageU16 disparity;
  };
  std::vector<std::unique_ptr<Worker>> workers;
  for (int w = 0; w < pool.size(); ++w)
    workers.push_back(
        std::make_unique<Worker>(Worker{Renderer(options.rig, options.render), make_rendered_frame(options.rig),
                                        ImageU16(options.rig.width, options.rig.height)}));
  std::atomic<int> done{0};
  std::mutex report;
  std::string failure;
  auto render = [&](int frame, int worker) {
    try {
      Worker& w = *workers[worker];
      sequence.render(frame, w.renderer, w.frame);
      const std::string i = std::to_string(frame);
      auto path = [&](const char* stem) { return (images / (stem + i + ".png")).string(); };
      write_png(path("BB_left_"), w.frame.left);
      write_png(path("BB_right_"), w.frame.right);
      // The emulated depth sensor shares the left camera's view: its colour image is the left one.
      fs::remove(path("SK_color_"));
      fs::create_hard_link(path("BB_left_"), path("SK_color_"));
      write_stb_depth(path("SK_depth_"), w.frame.depth_mm);
      write_png(path("mask_"), w.frame.mask);
      for (std::size_t k = 0; k < w.disparity.pixels.size(); ++k)
        w.disparity.pixels[k] =
            static_cast<std::uint16_t>(std::min(65535.0f, w.frame.disparity.pixels[k] * kDisparityPngScale + 0.5f));
      write_png(path("BB_disp_"), w.disparity);
      const int n = ++done;
      std::lock_guard lock(report);
      if (progress) progress(n);
    } catch (const std::exception& e) {
      std::lock_guard lock(report);
      if (failure.empty()) failure = "frame " + std::to_string(frame) + ": " + e.what();
    }
  };
  pool.run(options.frames, render);
  if (!failure.empty()) throw Error(name + ", " + failure);

  std::vector<HandJoints> joints(options.frames);
  MatArray pose{"pose", {26, static_cast<std::size_t>(options.frames)}, {}};
  MatArray scale{"handScale", {1, static_cast<std::size_t>(options.frames)}, {}};
  for (int f = 0; f < options.frames; ++f) {
    const SynthTruth t = sequence.truth(f);
    joints[f] = t.joints;
    pose.values.insert(pose.values.end(), t.pose.begin(), t.pose.end());
    scale.values.push_back(t.hand_scale);
  }
  // The depth sensor is the left camera here, so both label files hold the same joints.
  write_stb_labels((labels / (name + "_BB.mat")).string(), joints);
  write_stb_labels((labels / (name + "_SK.mat")).string(), joints);
  write_mat((labels / (name + "_pose.mat")).string(), {pose, scale});
}

}  // namespace sh::synth
