// `stereohand cameras`: the V4L2 devices found, their drivers, formats and sizes.
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "platform/v4l2_device.hpp"

namespace sh::app {
namespace {

void print_camera(const platform::CameraInfo& c) {
  if (!c.error.empty()) {
    std::printf("%s: %s\n", c.path.c_str(), c.error.c_str());
    return;
  }
  std::printf("%s: %s, driver %s%s\n", c.path.c_str(), c.card.c_str(), c.driver.c_str(),
              c.capture ? "" : " (not a video capture node)");
  for (const platform::CameraInfo::Format& f : c.formats) {
    std::printf("  %s (%s)\n", f.fourcc.c_str(), f.description.c_str());
    for (const std::string& size : f.sizes) std::printf("    %s\n", size.c_str());
  }
}

}  // namespace

void add_cameras(CLI::App& app) {
  auto* cmd = app.add_subcommand("cameras", "List the V4L2 devices: driver, formats, sizes and frame rates");
  auto dir = std::make_shared<std::string>("/dev");
  cmd->add_option("--dir", *dir, "Where the video* nodes are")->capture_default_str();
  cmd->callback([dir] {
    const auto paths = platform::video_device_paths(*dir);
    if (paths.empty()) std::printf("no camera found: no video* device in %s\n", dir->c_str());
    for (const std::string& p : paths) print_camera(platform::query_camera(p));
  });
}

}  // namespace sh::app
