// `stereohand cameras`: the V4L2 devices and libcamera cameras found, their drivers,
// formats and sizes.
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "platform/libcamera_device.hpp"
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

void print_libcameras(const platform::LibcameraList& list) {
  if (!list.error.empty()) {
    std::printf("libcamera: %s\n", list.error.c_str());
    return;
  }
  if (list.cameras.empty()) std::printf("libcamera %s: no camera found\n", list.version.c_str());
  for (std::size_t i = 0; i < list.cameras.size(); ++i) {
    const platform::LibcameraInfo& c = list.cameras[i];
    std::printf("libcamera:%zu: %s (%s)\n", i, c.id.c_str(), c.model.c_str());
    for (const std::string& f : c.formats) std::printf("  %s\n", f.c_str());
  }
}

}  // namespace

void add_cameras(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "cameras", "List the V4L2 devices (driver, formats, sizes, frame rates) and the libcamera cameras");
  auto dir = std::make_shared<std::string>("/dev");
  cmd->add_option("--dir", *dir, "Where the video* nodes are")->capture_default_str();
  cmd->callback([dir] {
    const auto paths = platform::video_device_paths(*dir);
    if (paths.empty()) std::printf("no camera found: no video* device in %s\n", dir->c_str());
    for (const std::string& p : paths) print_camera(platform::query_camera(p));
    print_libcameras(platform::list_libcameras());
  });
}

}  // namespace sh::app
