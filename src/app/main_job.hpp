#pragma once
#include <functional>
#include <string>
#include <vector>

#include "app/options.hpp"
#include "app/synth_args.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/semi_global.hpp"

namespace sh::app {

// The main job's settings, as `stereohand run` takes them.
struct MainJobOptions {
  std::string input = "synth";  // or stb:ROOT/images/SEQ, v4l2:DEVICE, v4l2:LEFT,RIGHT
  std::string camera_size;      // WxH of a device's frame; empty: 2560x720 side-by-side, else 1280x720
  double camera_fps = 30;
  std::string camera_format = "yuyv";  // or mjpeg
  std::string calibration;             // the cameras' stereo calibration (OpenCV YAML, or ROS LEFT,RIGHT)
  std::string tracker = "icppso";
  std::string stereo = "constrained";
  std::string overlay = "stereohand-run.png";
  std::string profile;        // file: loaded instead of the training phase, written after it
  std::string hand = "auto";  // the tracked hand: auto (found at each start), left or right
  std::string link;           // where poses go (platform/byte_link.hpp), none when empty
  int training_frames = 60;
  int overlay_frame = -1;  // -1: the last
  int threads = 2;
  SynthArgs synth;
  ConstrainedConfig pulls;
  std::string aggregation = kHandAggregation;
  int edge_step = SemiGlobalConfig{}.edge_step;
  // The device's place in the OS (platform/realtime.hpp), before anything starts.
  bool lock_memory = false;
  std::vector<int> cpus;         // empty: wherever the scheduler puts it
  std::vector<int> worker_cpus;  // stereo worker i on worker_cpus[i % size]; empty: not pinned
  int realtime_priority = 0;     // 0: the normal scheduler
  double memory_limit_mib = 0;   // start-up memory allowed; 0: no limit
};

// The training phase (skin model, then the user's hand shape) or a saved profile, then
// hand tracking frame by frame with the status line and the overlay PNG as its sinks. Throws sh::Error on bad settings
// or input. SIGTERM and SIGINT end it after the frame in hand (the link flushed, the
// camera closed); SIGHUP starts it again with the options `reread` gives (the
// configuration read again; when they do not read, the old ones and a warning), the
// input and the link reopened, the profile kept. SIGUSR1 starts it again likewise with
// the training phase first, its profile saved to --profile; the link's train and reload
// commands do as SIGUSR1 and SIGHUP.
void run_main_job(const MainJobOptions& options, const std::function<MainJobOptions()>& reread);

// `stereohand train`: the training phase alone on the input, its profile saved to
// --profile. Throws sh::Error without --profile, or when nothing was learnt.
void train_profile(const MainJobOptions& options);

}  // namespace sh::app
