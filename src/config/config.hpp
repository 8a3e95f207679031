#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// stereohand's configuration (docs/CONFIG.md): the board's compiled-in defaults, then a
// TOML file, then the command line, each overriding the one before it key by key. It is
// checked before the job touches any device, and every error names the key and where its
// value came from (FILE:LINE:COLUMN, or the command-line option).
namespace sh::config {

struct Config {
  struct Input {
    std::string source;  // synth, v4l2, libcamera or stb
    std::int64_t frames = 0;
    std::int64_t training_frames = 0;
    std::string sequence;  // stb: ROOT/images/SEQ
    std::string emulated;  // emulated: side-by-side|paired and its faults
    bool operator==(const Input&) const = default;
  } input;
  struct Camera {
    std::vector<std::string> devices;    // one side-by-side camera, or left and right
    std::int64_t width = 0, height = 0;  // 0 x 0: the input's usual size
    double fps = 0;
    std::string format;       // yuyv or mjpeg
    std::string calibration;  // a file, LEFT,RIGHT, or none when empty
    bool operator==(const Camera&) const = default;
  } camera;
  struct Synth {
    std::string background, poses;
    std::int64_t seed = 0;
    bool operator==(const Synth&) const = default;
  } synth;
  struct Stereo {
    std::string method, aggregation;
    std::int64_t threads = 0, edge_step = 0;
    double alpha = 0, beta = 0, hold = 0, min_support = 0;
    bool operator==(const Stereo&) const = default;
  } stereo;
  struct Tracking {
    std::string tracker, hand, profile;
    bool operator==(const Tracking&) const = default;
  } tracking;
  struct Link {
    std::string transport;  // none, serial, udp, file or stdout
    std::string device;     // serial
    std::int64_t baud = 0;
    bool rtscts = false;
    std::string host;  // udp
    std::int64_t port = 0;
    std::string path;  // file
    bool operator==(const Link&) const = default;
  } link;
  struct Output {
    std::string overlay;  // none when empty
    std::int64_t overlay_frame = 0;
    bool operator==(const Output&) const = default;
  } output;
  struct System {  // the process's place in the OS
    bool lock_memory = false;
    std::vector<std::int64_t> cpus;         // empty: wherever the scheduler puts it
    std::vector<std::int64_t> worker_cpus;  // stereo worker i on worker_cpus[i % size]; empty: not pinned
    std::int64_t realtime_priority = 0;
    double memory_limit_mib = 0;  // start-up memory allowed; 0: no limit
    bool operator==(const System&) const = default;
  } system;
  bool operator==(const Config&) const = default;
};

// Where each key's value came from: "FILE:LINE:COLUMN" or "command line --OPTION".
using Origins = std::map<std::string, std::string, std::less<>>;

struct Configured {
  Config config;
  Origins origins;
};

// The build's board (board/<name>.cmake).
std::string_view board_name();
// The configuration file `run` reads when it exists: /etc/stereohand/stereohand.toml.
std::string_view default_file();
// The board's defaults, parsed from the text installed as the default file.
Configured compiled_defaults();

// Sets the keys `text` (TOML) gives, with `source` and their lines as their origin. Throws
// sh::Error naming source, line, column and key for a syntax error, an unknown key
// (suggesting the nearest), a wrong type or a value out of range.
void apply_toml(std::string_view text, const std::string& source, Configured& into);
// The same for a file; a missing one, a folder or one over 64 KiB is an error naming it.
void apply_file(const std::string& path, Configured& into);
// `run`'s file: `given`, else `fallback` where it exists, else none.
std::optional<std::string> file_to_read(const std::string& given, const std::string& fallback);

// Every key's range or choices, and the keys one another needs (a camera input needs
// devices, a serial link a device...). Throws sh::Error naming the key and its origin.
void validate(const Configured& c);
// The files the configuration names for its input (the calibration) exist.
void check_files_exist(const Configured& c);

// Every key as TOML, in the order of docs/CONFIG.md; apply_toml reads it back to `c`.
std::string to_toml(const Config& c);

}  // namespace sh::config
