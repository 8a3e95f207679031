// The main job: the training phase (skin model, then the hand's shape), then hand tracking
// frame by frame, on a live synthetic scene (default) or replayed STB-layout data.
#include "app/main_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <utility>

#include "app/service_report.hpp"
#include "core/error.hpp"
#include "core/memory_ledger.hpp"
#include "link/pose_link.hpp"
#include "pipeline/overlay.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/status_line.hpp"
#include "pipeline/user_profile.hpp"
#include "platform/emulated_source.hpp"
#include "platform/libcamera_device.hpp"
#include "platform/realtime.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/stop_signals.hpp"
#include "rectify/rectifier.hpp"
#include "skin/skin_training.hpp"
#include "stereo/hand_stereo.hpp"
#include "synth/synth_source.hpp"
#ifdef STEREOHAND_HAVE_STB
#include "app/stb_training.hpp"
#endif

namespace sh::app {
namespace {

namespace fs = std::filesystem;

// A source, its rig and where the user's profile comes from: a saved one, else the
// training phase's frames (a fresh source each pass), else (STB data without a training
// sequence) the generic skin model and the default hand.
struct Input {
  std::unique_ptr<platform::FrameCorrection> correction;  // outlives the source that calls it
  std::unique_ptr<StereoSource> source;
  StereoRig rig;
  int frames = 0;
  std::function<std::unique_ptr<StereoSource>()> training;
  int training_frames = 0;
  std::string training_name;
  platform::CaptureSource* camera = nullptr;  // `source`, when it is a camera
};

// The cameras' trouble on the status stream when it happens (a lost camera, a bad buffer,
// a reopen), and their counters after the last frame.
class CameraReport final : public PoseSink {
 public:
  CameraReport(const platform::CaptureSource& camera, std::FILE* out) : camera_(camera), out_(out) {}
  void frame(const FrameOutcome& outcome) override {
    const platform::CaptureCounters& c = camera_.counters();
    const std::uint32_t events = c.lost + c.corrupt + c.reopens;
    if (events == events_ && outcome.frame.stale == stale_) return;
    events_ = events;
    stale_ = outcome.frame.stale;
    const std::string& last = camera_.last_trouble();
    const std::string_view now = outcome.health.trouble;
    std::fprintf(out_, "\n%s%s%s%.*s\n", last.c_str(), last.empty() ? "" : "; ",
                 now.empty() ? "streaming" : "now: ", static_cast<int>(now.size()), now.data());
  }
  void finish() override {
    const platform::CaptureCounters& c = camera_.counters();
    std::fprintf(out_,
                 "camera: %u fresh frames, %u stale; dropped %u by the camera, %u unpaired; %u corrupt, lost %u "
                 "times, reopened %u\n",
                 c.frames, c.stale, c.dropped_camera, c.dropped_pairing, c.corrupt, c.lost, c.reopens);
  }

 private:
  const platform::CaptureSource& camera_;
  std::FILE* out_;
  std::uint32_t events_ = 0;
  bool stale_ = false;
};

// Where the job reports: standard output, unless the poses go there.
std::FILE* report_to(const MainJobOptions& a) {
  return a.link == "stdout" ? stderr : stdout;
}

// Checked before the training phase, which takes a while.
void check_overlay_frame(int frame, int frames) {
  if (frames > 0 && frame >= frames)
    throw Error("--overlay-frame " + std::to_string(frame) + " is past the last frame");
}

// The live scene's options, checked.
synth::SynthOptions scene_options(const MainJobOptions& a) {
  const std::vector<synth::Background> backgrounds = a.synth.background_list();
  if (backgrounds.size() != 1) throw Error("--background: run takes one background");
  synth::SynthOptions o = a.synth.base();
  o.background = backgrounds[0];
  o.motion = a.synth.motion_list().front();
  if (a.training_frames < 2) throw Error("--training-frames must be at least 2");
  o.training_frames = a.training_frames;
  o.validate();
  check_overlay_frame(a.overlay_frame, o.frames);
  return o;
}

Input open_synth(const MainJobOptions& a) {
  const synth::SynthOptions o = scene_options(a);
  Input in;
  in.source = std::make_unique<synth::SynthSource>(o);
  in.rig = o.rig;
  in.frames = o.frames;
  in.training = [t = o.training()] { return std::make_unique<synth::SynthSource>(t); };
  in.training_frames = a.training_frames;
  in.training_name = std::to_string(a.training_frames) + " frames of " + o.training().sequence_name();
  return in;
}

Input open_stb(const MainJobOptions& a, const std::string& dir) {
#ifdef STEREOHAND_HAVE_STB
  auto replay = std::make_unique<StbReplay>(dir);
  Input in;
  in.rig = replay->rig();
  in.frames = std::min(replay->frames(), a.synth.frames);
  check_overlay_frame(a.overlay_frame, in.frames);
  in.source = std::move(replay);
  const std::string training = training_dir(dir);
  if (fs::is_directory(training)) {
    in.training = [training] { return std::make_unique<StbReplay>(training); };
    in.training_frames = StbReplay(training).frames();
    in.training_name = training;
  } else {
    std::fprintf(report_to(a), "no training sequence beside '%s': the generic skin model and the default hand\n",
                 dir.c_str());
  }
  return in;
#else
  (void)a;
  (void)dir;
  throw Error("this build replays no STB data (libmatio was not found)");
#endif
}

// Each fresh camera frame rectified in place (the scratch pair swapped in: no copy, no
// allocation after the first frame).
class Rectification final : public platform::FrameCorrection {
 public:
  Rectification(const StereoCalibration& calibration, int width, int height) : rectifier_(calibration, width, height) {}
  void apply(StereoFrame& frame) override {
    rectifier_.rectify(frame.left, frame.right, left_, right_);
    std::swap(frame.left, left_);
    std::swap(frame.right, right_);
  }
  const StereoRig& rig() const { return rectifier_.rig(); }
  void account(BufferList& buffers) const override {
    auto section = buffers.section("rectification");
    rectifier_.account(buffers);
    buffers.add("scratch pair", heap_bytes(left_) + heap_bytes(right_));
  }

 private:
  Rectifier rectifier_;
  ImageU8 left_, right_;
};

// The default rig's intrinsics scaled to the camera's size, for cameras without a calibration.
StereoRig scaled_default_rig(int width, int height) {
  StereoRig rig;
  const float sx = float(width) / rig.width, sy = float(height) / rig.height;
  rig.width = width;
  rig.height = height;
  rig.fx *= sx;
  rig.cx *= sx;
  rig.fy *= sy;
  rig.cy *= sy;
  return rig;
}

// The camera's next fresh frames, for the training phase: it borrows the camera, and a
// camera that gives no fresh frame for `max_stale` frames in a row ends the phase early.
class FreshFrames final : public StereoSource {
 public:
  explicit FreshFrames(StereoSource& camera, int max_stale = 5) : camera_(camera), max_stale_(max_stale) {}
  int width() const override { return camera_.width(); }
  int height() const override { return camera_.height(); }
  const StereoFrame* next() override {
    for (int stale = 0; stale <= max_stale_; ++stale) {
      const StereoFrame* f = camera_.next();
      if (!f || !f->stale) return f;
    }
    return nullptr;
  }

 private:
  StereoSource& camera_;
  int max_stale_;
};

// With --calibration the frames are rectified and the rig is the rectified one; else the
// default rig scaled to the negotiated size. The training phase (unless --profile loads)
// is the paper's: the user waves a hand in front of the cameras; its first frames teach
// the skin model, the next as many the hand's shape.
// `devices` after "v4l2:" or "libcamera:": one side-by-side camera, or two with a comma.
Input open_camera(const MainJobOptions& a, bool libcamera, const std::string& devices) {
  std::FILE* const out = report_to(a);
  // A calibration file's typo is reported before any device is touched.
  const std::optional<StereoCalibration> calibration =
      a.calibration.empty() ? std::nullopt : std::optional(read_calibration(a.calibration));
  const bool side_by_side = devices.find(',') == std::string::npos;
  std::string size = a.camera_size.empty() ? (side_by_side ? "2560x720" : "1280x720") : a.camera_size;
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width <= 0 || height <= 0)
    throw Error("--camera-size '" + size + "': expected WIDTHxHEIGHT, e.g. 2560x720");
  if (!(a.camera_fps > 0 && a.camera_fps <= 1000)) throw Error("--camera-fps must be in (0, 1000]");
  if (a.training_frames < 2) throw Error("--training-frames must be at least 2");
  Input in;
  const std::uint32_t format = a.camera_format == "mjpeg" ? platform::kMjpeg : platform::kYuyv;
  platform::CaptureOptions options;
  options.stop = &platform::interrupted();  // a signal must not wait for a silent camera
  auto camera = libcamera ? platform::open_libcamera_source(devices, format, width, height, a.camera_fps, options)
                          : platform::open_v4l2_source(devices, format, width, height, a.camera_fps, options);
  std::fprintf(out, "camera: %s\n", camera->describe_format().c_str());
  if (calibration) {
    require_image_size(*calibration, camera->width(), camera->height());
    auto rectification = std::make_unique<Rectification>(*calibration, camera->width(), camera->height());
    in.rig = rectification->rig();
    camera->set_correction(rectification.get());
    in.correction = std::move(rectification);
    std::fprintf(out, "rig: rectified from %s: fx %.1f, cx %.1f, cy %.1f, baseline %.1f mm\n", a.calibration.c_str(),
                 in.rig.fx, in.rig.cx, in.rig.cy, in.rig.baseline_mm);
  } else {
    in.rig = scaled_default_rig(camera->width(), camera->height());
    std::fprintf(out, "rig: the default intrinsics scaled to %dx%d (no --calibration)\n", in.rig.width, in.rig.height);
  }
  in.frames = a.synth.frames;
  check_overlay_frame(a.overlay_frame, in.frames);
  in.camera = camera.get();
  in.training = [live = camera.get()] { return std::make_unique<FreshFrames>(*live); };
  in.training_frames = a.training_frames;
  in.training_name =
      "the camera: wave a hand in front of it for twice " + std::to_string(a.training_frames) + " frames";
  in.source = std::move(camera);
  return in;
}

// The live scene through emulated cameras (its frames already rectified: the scene's rig).
// The user's waving hand of the training phase comes through emulated cameras of its own:
// the scene's short loop moves too little for the background model.
Input open_emulated(const MainJobOptions& a, const std::string& spec) {
  if (!a.calibration.empty()) throw Error("--input emulated: its frames are rectified already; no --calibration");
  platform::EmulatedOptions cameras = platform::parse_emulated(spec);
  cameras.fps = a.camera_fps;
  const synth::SynthOptions o = scene_options(a);
  auto camera = platform::open_emulated_source(cameras, o);
  std::fprintf(report_to(a), "camera: %s\n", camera->describe_format().c_str());
  Input in;
  in.rig = o.rig;
  in.frames = o.frames;
  cameras.faults.clear();
  in.training = [cameras, t = o.training()] { return platform::open_emulated_source(cameras, t); };
  in.training_frames = a.training_frames;
  in.training_name =
      std::to_string(a.training_frames) + " frames of " + o.training().sequence_name() + " through emulated cameras";
  in.camera = camera.get();
  in.source = std::move(camera);
  return in;
}

Input open_input(const MainJobOptions& a) {
  if (a.input == "synth") return open_synth(a);
  if (a.input.rfind("stb:", 0) == 0) return open_stb(a, a.input.substr(4));
  if (a.input.rfind("v4l2:", 0) == 0) return open_camera(a, false, a.input.substr(5));
  if (a.input.rfind("libcamera:", 0) == 0) return open_camera(a, true, a.input.substr(10));
  if (a.input.rfind("emulated:", 0) == 0) return open_emulated(a, a.input.substr(9));
  throw Error(
      "--input must be synth, stb:DIR, v4l2:DEVICE, v4l2:LEFT,RIGHT, libcamera:A or libcamera:A,B, or "
      "emulated:LAYOUT[,...]; got '" +
      a.input + "'");
}

// A board learns once per user and scene: a saved profile that loads replaces the
// training phase; one that does not (missing, corrupt, another version) is reported and
// learnt anew.
bool load_saved_profile(const std::string& path, UserProfile& profile, std::FILE* out) {
  if (path.empty() || !fs::exists(path)) return false;
  try {
    profile = load_profile(path);
    std::fprintf(out, "profile loaded from %s\n", path.c_str());
    return true;
  } catch (const Error& e) {
    std::fprintf(out, "warning: %s; training a new one now, saved over it once learnt\n", e.what());
    return false;
  }
}

HandPipeline make_pipeline(const MainJobOptions& a, const StereoRig& rig, const SkinModel& skin) {
  track::TrackerConfig config;
  if (a.tracker == "pso") config = config.as_pso();
  StereoConfig stereo_config = hand_stereo_config(rig, -1, 0, a.threads, aggregation_named(a.aggregation));
  stereo_config.semi_global.edge_step = a.edge_step;
  stereo_config.worker_cpus = a.worker_cpus;
  const StereoKind kind = a.stereo == "traditional" ? StereoKind::traditional : StereoKind::constrained;
  std::optional<track::Handedness> side;
  if (a.hand != "auto") side = a.hand == "left" ? track::Handedness::left : track::Handedness::right;
  return HandPipeline(rig, stereo_config, kind, skin, config, side, a.pulls);
}

// A training source that ends when a signal (or the link) asks the job to stop, reload or
// train; each frame lets the link, when there is one, send its status when due or asked.
class UntilInterrupted final : public StereoSource {
 public:
  UntilInterrupted(std::unique_ptr<StereoSource> source, link::PoseLink* poses)
      : source_(std::move(source)), poses_(poses) {}
  int width() const override { return source_->width(); }
  int height() const override { return source_->height(); }
  const StereoFrame* next() override {
    if (poses_) poses_->idle();
    return platform::interrupted() ? nullptr : source_->next();
  }

 private:
  std::unique_ptr<StereoSource> source_;
  link::PoseLink* poses_;
};

// The training phase: the skin model from the moving foreground, then the user's hand
// shape from tracking the same frames with it. Nothing learnt (the generic profile for
// now, the next start learns again) without training frames, when a camera's show no
// moving hand, or when a signal cuts the phase short.
std::optional<UserProfile> learn_profile(const MainJobOptions& a, const Input& in, link::PoseLink* poses) {
  if (!in.training) return std::nullopt;
  std::fprintf(report_to(a), "training the skin model on %s\n", in.training_name.c_str());
  UserProfile profile{SkinModel::generic(), {}};
  UntilInterrupted skin_frames(in.training(), poses);
  try {
    profile.skin = train_skin_model(skin_frames, in.training_frames, "the training phase");
  } catch (const Error& e) {
    if (platform::interrupted()) return std::nullopt;
    if (!in.camera) throw;
    // A board's service must keep running.
    std::fprintf(report_to(a),
                 "warning: %s: the generic skin model and the default hand for now; to train again, wave a hand in "
                 "front of the cameras and send SIGUSR1 or the link's train command (or run stereohand train)\n",
                 e.what());
    return std::nullopt;
  }
  HandPipeline pipeline = make_pipeline(a, in.rig, profile.skin);
  UntilInterrupted shape_frames(in.training(), poses);
  run_frames(shape_frames, pipeline, in.training_frames, {});
  if (platform::interrupted()) return std::nullopt;
  profile.hand = pipeline.tracker().user_shape();
  if (!a.profile.empty()) {
    save_profile(a.profile, profile);
    std::fprintf(report_to(a), "profile saved to %s\n", a.profile.c_str());
  }
  return profile;
}

void report_link(const link::LinkWriter& writer, std::FILE* out) {
  const std::string error = writer.last_error();
  std::fprintf(out, "link %s: %u dropped, %u failures%s%s\n", writer.name().c_str(), writer.dropped(),
               writer.failures(), error.empty() ? "" : "; last error: ", error.c_str());
  if (writer.commands_taken() + writer.commands_refused() > 0)
    std::fprintf(out, "link commands: %u taken, %u refused\n", writer.commands_taken(), writer.commands_refused());
  const link::LatencyRecord& latency = writer.latency();
  if (latency.count() == 0) return;
  std::fprintf(out, "link latency, capture to the last byte handed to the link: %s\n", link::describe(latency).c_str());
}

// The user's profile across reloads: loaded or learnt once per profile path, or learnt
// again when training is asked for.
struct KeptProfile {
  std::string path;
  std::optional<UserProfile> profile;
  bool train = false;  // the next start trains whatever there is
};

// The link, when there is one, hears of the training phase and what came of it.
UserProfile user_profile(const MainJobOptions& a, const Input& in, KeptProfile& kept, link::PoseLink* poses) {
  std::FILE* const out = report_to(a);
  const bool train = std::exchange(kept.train, false);
  if (!train && kept.profile && kept.path == a.profile) {
    std::fprintf(out, "profile kept from the last start\n");
    return *kept.profile;
  }
  UserProfile profile{SkinModel::generic(), {}};
  if (!train && load_saved_profile(a.profile, profile, out)) {
    kept = {a.profile, profile};
    return profile;
  }
  if (poses) poses->note_profile(link::Profile::training);
  if (const std::optional<UserProfile> learnt = learn_profile(a, in, poses)) kept = {a.profile, *learnt};
  // A training that learnt nothing leaves the profile held before it, if any.
  const bool held = kept.profile && kept.path == a.profile;
  if (poses) poses->note_profile(held ? link::Profile::ready : link::Profile::untrained);
  return held ? *kept.profile : profile;
}

// The link's command counts across the job's starts: the host sees its train counted.
struct KeptCommands {
  std::uint32_t taken = 0, refused = 0;
};

// The host's train and reload commands ask as SIGUSR1 and SIGHUP do (the writer's thread).
void on_link_command(link::CommandCode command) {
  if (command == link::CommandCode::train) platform::ask(platform::SignalRequest::train);
  if (command == link::CommandCode::reload) platform::ask(platform::SignalRequest::reload);
}

// A board's OS settings: each done, or a warning saying why not.
void say_done(std::FILE* out, const std::string& what, const std::string& failed) {
  if (failed.empty())
    std::fprintf(out, "%s\n", what.c_str());
  else
    std::fprintf(out, "warning: %s: not done: %s\n", what.c_str(), failed.c_str());
}

// Before any thread starts, so that they all inherit the CPUs and the priority.
void take_place(const MainJobOptions& a, std::FILE* out) {
  if (!a.cpus.empty()) {
    std::string list;
    for (const int cpu : a.cpus) {
      if (!list.empty()) list += ',';
      list += std::to_string(cpu);
    }
    say_done(out, "threads on CPUs " + list, platform::pin_to_cpus(a.cpus));
  }
  if (a.realtime_priority > 0)
    say_done(out, "real-time priority " + std::to_string(a.realtime_priority),
             platform::use_realtime_priority(a.realtime_priority));
}

// Once per start, not per frame: the pool pinned its threads when it was made.
void report_workers(const ThreadPool& pool, std::FILE* out) {
  if (pool.placement().empty()) return;
  std::fprintf(out, "%sstereo workers (0: the frame loop's thread): %s\n", pool.refused_a_pin() ? "warning: " : "",
               pool.placement().c_str());
}

// One start of the job, until its frames are done or a signal ends the loop.
void run_job(const MainJobOptions& a, KeptProfile& kept, KeptCommands& commands) {
  std::FILE* const out = report_to(a);
  take_place(a, out);
  MemoryLedger memory;
  memory.begin("input");
  Input in = open_input(a);
  // Before the training phase: the host hears of it, and its commands come in meanwhile.
  memory.begin("link");
  std::optional<link::LinkWriter> writer;
  std::optional<link::PoseLink> poses;
  if (!a.link.empty()) {
    writer.emplace(platform::make_sink(a.link), link::LinkWriterConfig{.measure_latency = in.camera != nullptr,
                                                                       .on_command = on_link_command,
                                                                       .commands_taken = commands.taken,
                                                                       .commands_refused = commands.refused});
    const StereoRig& r = in.rig;
    poses.emplace(*writer, link::make_hello(r.width, r.height, r.fx, r.fy, r.cx, r.cy, r.baseline_mm));
  }
  memory.begin("profile");
  const UserProfile profile = user_profile(a, in, kept, poses ? &*poses : nullptr);
  const auto keep_commands = [&] {
    if (writer) commands = {writer->commands_taken(), writer->commands_refused()};
  };
  if (platform::interrupted()) return keep_commands();  // a signal in the training phase
  std::fprintf(out, "%s\n", describe_hand(profile.hand).c_str());
  memory.begin("pipeline");
  HandPipeline pipeline = make_pipeline(a, in.rig, profile.skin);
  pipeline.tracker().set_user_shape(profile.hand);
  report_workers(pipeline.stereo_pool(), out);
  memory.begin("sinks");
  StatusLine status(out, in.frames, isatty(fileno(out)));
  OverlayPng overlay(a.overlay, a.overlay_frame < 0 ? in.frames - 1 : a.overlay_frame, in.rig);
  ServiceReport service;  // first: its stopping message goes out before the link's flush
  std::vector<PoseSink*> sinks{&service, &status};
  if (!a.overlay.empty()) sinks.push_back(&overlay);
  std::optional<CameraReport> camera_report;
  if (in.camera) sinks.push_back(&camera_report.emplace(*in.camera, out));
  if (poses) sinks.push_back(&*poses);
  memory.end();
  if (in.camera) memory.add("camera buffers", in.camera->mapped_bytes());
  in.source->account(memory.listed("input"));
  if (in.correction) in.correction->account(memory.listed("input"));
  if (writer) writer->account(memory.listed("link"));
  pipeline.account(memory.listed("pipeline"));
  memory.report(out, static_cast<std::size_t>(a.memory_limit_mib * (1 << 20)));
  if (a.lock_memory) say_done(out, "memory locked", platform::lock_memory());
  run_frames(*in.source, pipeline, in.frames, sinks, &platform::interrupted());
  if (writer) report_link(*writer, out);
  keep_commands();
}

}  // namespace

void run_main_job(const MainJobOptions& options, const std::function<MainJobOptions()>& reread) {
  platform::catch_stop_signals();
  KeptProfile kept;
  KeptCommands commands;
  MainJobOptions a = options;
  run_job(a, kept, commands);
  while (const std::optional<platform::Restart> restart = platform::take_restart()) {
    if (restart->reload) {
      try {
        a = reread();
        std::fprintf(report_to(a), "SIGHUP: starting again, the configuration read again and the input reopened\n");
      } catch (const Error& e) {
        std::fprintf(report_to(a), "warning: SIGHUP: %s; starting again with the options as they were\n", e.what());
      }
    }
    if (restart->train) {
      std::fprintf(report_to(a), "training asked for (SIGUSR1 or the link): the training phase again, on the input\n");
      kept.train = true;
    }
    run_job(a, kept, commands);
  }
}

void train_profile(const MainJobOptions& a) {
  if (a.profile.empty()) throw Error("train: no --profile FILE (or tracking.profile) to save the profile to");
  platform::catch_stop_signals();
  const Input in = open_input(a);
  if (!in.training) throw Error("train: the input '" + a.input + "' has no training frames");
  const std::optional<UserProfile> learnt = learn_profile(a, in, nullptr);
  if (!learnt)
    throw Error(platform::interrupted() ? "train: stopped in the training phase; nothing saved"
                                        : "train: nothing learnt; nothing saved");
  std::fprintf(report_to(a), "%s\n", describe_hand(learnt->hand).c_str());
}

}  // namespace sh::app
