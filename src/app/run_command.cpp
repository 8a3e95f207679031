// `stereohand run` and `stereohand train`: the main job's options.
#include <memory>

#include "app/commands.hpp"
#include "app/main_job.hpp"
#include "app/options.hpp"
#include "app/run_config.hpp"

namespace sh::app {
namespace {

// Where a board puts the binary: locked memory, CPUs, priority, its memory limit.
void add_placement_options(CLI::App& cmd, MainJobOptions& a) {
  cmd.add_flag("--mlock", a.lock_memory, "Lock the process's memory (mlockall), so it is never paged out");
  cmd.add_option("--cpus", a.cpus, "The CPUs every thread runs on, e.g. 2,3")
      ->delimiter(',')
      ->check(CLI::Range(0, 1023));
  cmd.add_option("--worker-cpus", a.worker_cpus,
                 "The CPU of each stereo worker thread, worker i on the i-th (modulo), e.g. 4,5,6,7")
      ->delimiter(',')
      ->check(CLI::Range(0, 1023));
  cmd.add_option("--realtime", a.realtime_priority, "SCHED_FIFO priority 1-99 for every thread (0: normal)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  cmd.add_option("--memory-limit", a.memory_limit_mib, "Start-up memory allowed, MiB (0: no limit)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
}

// The main job's options on `cmd`, and `job` to run with them.
void add_job_options(CLI::App* cmd, const ConfiguredJob& job) {
  auto a = std::make_shared<MainJobOptions>();
  set_job_options(config::compiled_defaults().config, *a);  // shown as the options' defaults
  a->synth.add(*cmd);
  cmd->get_option("--frames")->description("Frames to run; 0 on camera input: until SIGTERM or SIGINT");
  cmd->add_option(
         "--input", a->input,
         "synth (a live synthetic scene, in memory), stb:ROOT/images/SEQ, v4l2:/dev/video0 (a side-by-side "
         "camera), v4l2:/dev/video0,/dev/video2 (two cameras, paired by timestamp), libcamera:0,1 (two libcamera "
         "cameras by index or id, paired by sensor timestamp), libcamera:0 (a side-by-side one) or "
         "emulated:side-by-side|paired[,loop=N][,FAULT@FRAME[+COUNT]...] (the live scene served as a camera would, "
         "with faults: lost@300+2s, corrupt@500, truncated@510+3, step@700, hand-away@900+90)")
      ->capture_default_str();
  cmd->add_option("--camera-size", a->camera_size,
                  "A camera's frame, WIDTHxHEIGHT (default 2560x720 side-by-side, 1280x720 for each of two)");
  cmd->add_option("--camera-fps", a->camera_fps, "The cameras' frame rate")->capture_default_str();
  cmd->add_option("--camera-format", a->camera_format, "What the cameras send: yuyv or mjpeg")
      ->check(CLI::IsMember({"yuyv", "mjpeg"}))
      ->capture_default_str();
  cmd->add_option("--calibration", a->calibration,
                  "The cameras' stereo calibration: an OpenCV FileStorage YAML (stereoCalibrate / stereoRectify, as "
                  "stereohand-lab calibrate writes it) or LEFT.yaml,RIGHT.yaml (ROS camera_info)");
  cmd->add_option("--training-frames", a->training_frames,
                  "Frames of each half of the training phase: skin model, then hand shape (generated or camera input)")
      ->capture_default_str();
  cmd->add_option("--tracker", a->tracker, "icppso or pso")
      ->check(CLI::IsMember({"icppso", "pso"}))
      ->capture_default_str();
  cmd->add_option("--stereo", a->stereo, "constrained or traditional")
      ->check(CLI::IsMember({"constrained", "traditional"}))
      ->capture_default_str();
  add_pull_options(*cmd, a->pulls);
  add_aggregation_option(*cmd, a->aggregation);
  add_edge_step_option(*cmd, a->edge_step);
  cmd->add_option("--overlay", a->overlay, "PNG of the model drawn over the left image")->capture_default_str();
  cmd->add_option("--overlay-frame", a->overlay_frame, "Frame drawn (-1: the last)")->capture_default_str();
  cmd->add_option("--threads", a->threads, "Stereo worker threads")->capture_default_str();
  cmd->add_option("--profile", a->profile,
                  "The user's profile (skin model and hand shape): used instead of the training phase when it "
                  "loads, written after training");
  cmd->add_option("--track-hand", a->hand, "The hand tracked: auto (found at every start), left or right")
      ->check(CLI::IsMember({"auto", "left", "right"}))
      ->capture_default_str();
  cmd->add_option("--link", a->link,
                  "Where the poses go (docs/protocol.md): serial:PATH[,BAUD][,rtscts], udp:HOST:PORT, file:PATH "
                  "or stdout");
  add_placement_options(*cmd, *a);
  auto config_args = std::make_shared<RunConfigArguments>();
  add_config_options(*cmd, *config_args);
  cmd->callback([cmd, a, config_args, job] { run_configured(*cmd, *a, *config_args, job); });
}

}  // namespace

void add_run(CLI::App& app) {
  add_job_options(
      app.add_subcommand("run",
                         "The main job: learn the skin model and the hand's shape, then track the hand frame by frame"),
      run_main_job);
}

void add_train(CLI::App& app) {
  add_job_options(
      app.add_subcommand("train",
                         "The training phase alone (skin model, then the hand's shape) on the input, "
                         "its profile saved to --profile for the next run"),
      [](const MainJobOptions& options, const std::function<MainJobOptions()>&) { train_profile(options); });
}

}  // namespace sh::app
