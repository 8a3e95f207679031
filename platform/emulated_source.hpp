#pragma once
#include <memory>
#include <string_view>
#include <vector>

#include "platform/emulated_camera.hpp"
#include "platform/stereo_capture.hpp"
#include "synth/synth_source.hpp"

// The emulated cameras behind `--input emulated:...`: a synthetic scene rendered at
// start-up into YUYV buffers and served by EmulatedCameras through the real capture
// sources (side by side, or a pair matched by timestamp), faults and all. It carries no
// ground truth: the frame loop sees only images, as from a camera.
namespace sh::platform {

struct EmulatedOptions {
  bool paired = false;  // two cameras; else one side-by-side camera
  int loop = 30;        // scene frames rendered, played forward and back
  std::vector<Fault> faults;
  double fps = 30;
};

// `spec` after "emulated:": side-by-side or paired, then comma-separated loop=N and
// faults (parse_fault). Throws sh::Error naming what it cannot read.
EmulatedOptions parse_emulated(std::string_view spec);

// Renders `scene` (its rig is each view's) for `options`, then opens the cameras.
std::unique_ptr<CaptureSource> open_emulated_source(const EmulatedOptions& options, const synth::SynthOptions& scene,
                                                    const CaptureOptions& capture = {});

}  // namespace sh::platform
