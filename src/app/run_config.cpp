// `run`'s configuration: the options given on the command line over the file's keys, and
// the job's options from the merged keys.
#include "app/run_config.hpp"

#include <charconv>
#include <cstdio>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "platform/byte_link.hpp"

namespace sh::app {
namespace {

using config::Config;
using Given = const MainJobOptions&;

std::vector<std::string> split_keeping_empty(const std::string& list) {
  std::vector<std::string> items;
  for (std::size_t at = 0;;) {
    const std::size_t comma = list.find(',', at);
    items.push_back(list.substr(at, comma == std::string::npos ? comma : comma - at));
    if (comma == std::string::npos) return items;
    at = comma + 1;
  }
}

std::string comma_joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

void set_input(const std::string& spec, Config& c) {
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (spec == "synth") {
    c.input.source = spec;
  } else if (kind == "stb" && colon != std::string::npos) {
    c.input.source = kind;
    c.input.sequence = rest;
  } else if (kind == "emulated" && colon != std::string::npos) {
    c.input.source = kind;
    c.input.emulated = rest;
  } else if ((kind == "v4l2" || kind == "libcamera") && colon != std::string::npos) {
    c.input.source = kind;
    c.camera.devices = split_keeping_empty(rest);
  } else {
    throw Error(
        "--input must be synth, stb:DIR, v4l2:DEVICE, v4l2:LEFT,RIGHT, libcamera:A or libcamera:A,B, or "
        "emulated:SPEC; got '" +
        spec + "'");
  }
}

std::string input_spec(const Config& c) {
  if (c.input.source == "synth") return c.input.source;
  if (c.input.source == "stb") return "stb:" + c.input.sequence;
  if (c.input.source == "emulated") return "emulated:" + c.input.emulated;
  return c.input.source + ":" + comma_joined(c.camera.devices);
}

bool whole_number(std::string_view text, std::int64_t& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc{} && end == text.data() + text.size();
}

void set_camera_size(const std::string& size, Config& c) {
  const std::size_t x = size.find('x');
  const std::string_view text = size;
  if (x == std::string::npos || !whole_number(text.substr(0, x), c.camera.width) ||
      !whole_number(text.substr(x + 1), c.camera.height))
    throw Error("--camera-size '" + size + "': expected WIDTHxHEIGHT, e.g. 2560x720");
}

void set_link(const std::string& spec, Config& c) {
  Config::Link& link = c.link;
  if (spec.empty()) {
    link.transport = "none";
    return;
  }
  const platform::LinkSpec parsed = platform::parse_link_spec(spec);
  link.transport = parsed.kind;
  if (parsed.kind == "serial") {
    link.device = parsed.path;
    link.baud = parsed.baud;
    link.rtscts = parsed.rtscts;
  } else if (parsed.kind == "udp") {
    link.host = parsed.host;
    link.port = parsed.port;
  } else if (parsed.kind == "file") {
    link.path = parsed.path;
  }
}

std::string link_spec(const Config::Link& link) {
  if (link.transport == "none") return "";
  if (link.transport == "serial")
    return "serial:" + link.device + "," + std::to_string(link.baud) + (link.rtscts ? ",rtscts" : "");
  if (link.transport == "udp") return "udp:" + link.host + ":" + std::to_string(link.port);
  if (link.transport == "file") return "file:" + link.path;
  return link.transport;
}

// A `run` option with a key: the keys it sets and how.
struct KeyOption {
  const char* name;
  std::vector<std::string_view> keys;
  void (*apply)(Given, Config&);
};

const std::vector<KeyOption>& key_options() {
  static const std::vector<KeyOption> options = {
      {"--input",
       {"input.source", "input.sequence", "input.emulated", "camera.devices"},
       [](Given o, Config& c) { set_input(o.input, c); }},
      {"--frames", {"input.frames"}, [](Given o, Config& c) { c.input.frames = o.synth.frames; }},
      {"--training-frames",
       {"input.training_frames"},
       [](Given o, Config& c) { c.input.training_frames = o.training_frames; }},
      {"--camera-size",
       {"camera.width", "camera.height"},
       [](Given o, Config& c) { set_camera_size(o.camera_size, c); }},
      {"--camera-fps", {"camera.fps"}, [](Given o, Config& c) { c.camera.fps = o.camera_fps; }},
      {"--camera-format", {"camera.format"}, [](Given o, Config& c) { c.camera.format = o.camera_format; }},
      {"--calibration", {"camera.calibration"}, [](Given o, Config& c) { c.camera.calibration = o.calibration; }},
      {"--background", {"synth.background"}, [](Given o, Config& c) { c.synth.background = o.synth.backgrounds; }},
      {"--poses", {"synth.poses"}, [](Given o, Config& c) { c.synth.poses = o.synth.poses; }},
      {"--seed", {"synth.seed"}, [](Given o, Config& c) { c.synth.seed = static_cast<std::int64_t>(o.synth.seed); }},
      {"--stereo", {"stereo.method"}, [](Given o, Config& c) { c.stereo.method = o.stereo; }},
      {"--aggregation", {"stereo.aggregation"}, [](Given o, Config& c) { c.stereo.aggregation = o.aggregation; }},
      {"--threads", {"stereo.threads"}, [](Given o, Config& c) { c.stereo.threads = o.threads; }},
      {"--edge-step", {"stereo.edge_step"}, [](Given o, Config& c) { c.stereo.edge_step = o.edge_step; }},
      {"--alpha", {"stereo.alpha"}, [](Given o, Config& c) { c.stereo.alpha = o.pulls.alpha; }},
      {"--beta", {"stereo.beta"}, [](Given o, Config& c) { c.stereo.beta = o.pulls.beta; }},
      {"--hold", {"stereo.hold"}, [](Given o, Config& c) { c.stereo.hold = o.pulls.hold; }},
      {"--min-support", {"stereo.min_support"}, [](Given o, Config& c) { c.stereo.min_support = o.pulls.min_support; }},
      {"--tracker", {"tracking.tracker"}, [](Given o, Config& c) { c.tracking.tracker = o.tracker; }},
      {"--track-hand", {"tracking.hand"}, [](Given o, Config& c) { c.tracking.hand = o.hand; }},
      {"--profile", {"tracking.profile"}, [](Given o, Config& c) { c.tracking.profile = o.profile; }},
      {"--link",
       {"link.transport", "link.device", "link.baud", "link.rtscts", "link.host", "link.port", "link.path"},
       [](Given o, Config& c) { set_link(o.link, c); }},
      {"--overlay", {"output.overlay"}, [](Given o, Config& c) { c.output.overlay = o.overlay; }},
      {"--overlay-frame",
       {"output.overlay_frame"},
       [](Given o, Config& c) { c.output.overlay_frame = o.overlay_frame; }},
      {"--mlock", {"system.lock_memory"}, [](Given o, Config& c) { c.system.lock_memory = o.lock_memory; }},
      {"--cpus", {"system.cpus"}, [](Given o, Config& c) { c.system.cpus.assign(o.cpus.begin(), o.cpus.end()); }},
      {"--worker-cpus",
       {"system.worker_cpus"},
       [](Given o, Config& c) { c.system.worker_cpus.assign(o.worker_cpus.begin(), o.worker_cpus.end()); }},
      {"--realtime",
       {"system.realtime_priority"},
       [](Given o, Config& c) { c.system.realtime_priority = o.realtime_priority; }},
      {"--memory-limit",
       {"system.memory_limit_mib"},
       [](Given o, Config& c) { c.system.memory_limit_mib = o.memory_limit_mib; }},
  };
  return options;
}

void apply_given(const CLI::App& cmd, Given given, config::Configured& c) {
  for (const KeyOption& option : key_options()) {
    if (cmd.get_option(option.name)->count() == 0) continue;
    option.apply(given, c.config);
    for (std::string_view key : option.keys) c.origins[std::string(key)] = std::string("command line ") + option.name;
  }
}

void print_config(const config::Config& c, const std::optional<std::string>& file) {
  std::printf("# stereohand run's configuration (board %s): the compiled-in defaults < %s < the command line\n%s",
              std::string(config::board_name()).c_str(), file ? file->c_str() : "no configuration file",
              config::to_toml(c).c_str());
}

// The board's defaults, the file (when there is one) and the options given, validated.
config::Configured merged(const CLI::App& cmd, Given given, const RunConfigArguments& args,
                          std::optional<std::string>& file) {
  config::Configured c = config::compiled_defaults();
  file = config::file_to_read(args.file, std::string(config::default_file()));
  if (file) config::apply_file(*file, c);
  apply_given(cmd, given, c);
  config::validate(c);
  return c;
}

}  // namespace

void add_config_options(CLI::App& cmd, RunConfigArguments& args) {
  cmd.add_option("--config", args.file,
                 "The configuration file (TOML, docs/CONFIG.md), read instead of " +
                     std::string(config::default_file()) +
                     " (read where it exists); the options given here override its keys");
  cmd.add_flag("--print-config", args.print,
               "Print the configuration a run would use (the board's defaults < the file < the options given) as "
               "TOML, and exit");
}

void set_job_options(const Config& c, MainJobOptions& o) {
  o.input = input_spec(c);
  o.synth.frames = static_cast<int>(c.input.frames);
  o.training_frames = static_cast<int>(c.input.training_frames);
  o.camera_size = c.camera.width ? std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) : "";
  o.camera_fps = c.camera.fps;
  o.camera_format = c.camera.format;
  o.calibration = c.camera.calibration;
  o.synth.backgrounds = c.synth.background;
  o.synth.poses = c.synth.poses;
  o.synth.seed = static_cast<unsigned long long>(c.synth.seed);
  o.stereo = c.stereo.method;
  o.aggregation = c.stereo.aggregation;
  o.threads = static_cast<int>(c.stereo.threads);
  o.edge_step = static_cast<int>(c.stereo.edge_step);
  o.pulls.alpha = static_cast<float>(c.stereo.alpha);
  o.pulls.beta = static_cast<float>(c.stereo.beta);
  o.pulls.hold = static_cast<float>(c.stereo.hold);
  o.pulls.min_support = static_cast<float>(c.stereo.min_support);
  o.tracker = c.tracking.tracker;
  o.hand = c.tracking.hand;
  o.profile = c.tracking.profile;
  o.link = link_spec(c.link);
  o.overlay = c.output.overlay;
  o.overlay_frame = static_cast<int>(c.output.overlay_frame);
  o.lock_memory = c.system.lock_memory;
  o.cpus.assign(c.system.cpus.begin(), c.system.cpus.end());
  o.worker_cpus.assign(c.system.worker_cpus.begin(), c.system.worker_cpus.end());
  o.realtime_priority = static_cast<int>(c.system.realtime_priority);
  o.memory_limit_mib = c.system.memory_limit_mib;
}

void run_configured(const CLI::App& cmd, Given given, const RunConfigArguments& args, const ConfiguredJob& run) {
  if (args.print) {
    std::optional<std::string> file;
    print_config(merged(cmd, given, args, file).config, file);
    return;
  }
  auto job_options = [&cmd, given = MainJobOptions(given), args] {
    std::optional<std::string> file;
    const config::Configured c = merged(cmd, given, args, file);
    config::check_files_exist(c);
    MainJobOptions job = given;
    set_job_options(c.config, job);
    return job;
  };
  run(job_options(), job_options);
}

}  // namespace sh::app
