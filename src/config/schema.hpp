#pragma once
// The configuration's keys (docs/CONFIG.md), inside src/config: their kinds, ranges and
// choices, and a visitor over them that reading, checking and printing share.
#include <span>
#include <string>
#include <string_view>

#include "config/config.hpp"

namespace sh::config {

struct IntKey {
  std::string_view name;
  std::int64_t lo, hi;
};
struct NumberKey {
  std::string_view name;
  double lo, hi;
  bool above_lo = false;  // lo itself is out of range
};
struct ChoiceKey {
  std::string_view name;
  std::span<const std::string_view> choices;
};
struct TextKey {
  std::string_view name;
};
struct FlagKey {
  std::string_view name;
};
struct ListKey {
  std::string_view name;
  std::size_t max_items;
  std::string_view item;  // what one item is, for messages
};
struct IntListKey {
  std::string_view name;
  std::int64_t lo, hi;  // each item's range
};

inline constexpr std::string_view kSources[] = {"synth", "v4l2", "libcamera", "stb", "emulated"};
inline constexpr std::string_view kFormats[] = {"yuyv", "mjpeg"};
inline constexpr std::string_view kBackgrounds[] = {"B1", "B2", "B3", "B4", "B5", "B6"};
inline constexpr std::string_view kPoses[] = {"counting", "random"};
inline constexpr std::string_view kMethods[] = {"constrained", "traditional"};
inline constexpr std::string_view kAggregations[] = {"semiglobal", "guided"};
inline constexpr std::string_view kTrackers[] = {"icppso", "pso"};
inline constexpr std::string_view kHands[] = {"auto", "left", "right"};
inline constexpr std::string_view kTransports[] = {"none", "serial", "udp", "file", "stdout"};
inline constexpr double kMaxPull = 1000;

// f(key, field) for every key and its field in `c` (a Config, or a const one), in the
// documented order, sections together.
template <typename C, typename F>
void visit_keys(C& c, F&& f) {
  f(ChoiceKey{"input.source", kSources}, c.input.source);
  f(IntKey{"input.frames", 0, 1'000'000'000}, c.input.frames);
  f(IntKey{"input.training_frames", 2, 100'000}, c.input.training_frames);
  f(TextKey{"input.sequence"}, c.input.sequence);
  f(TextKey{"input.emulated"}, c.input.emulated);
  f(ListKey{"camera.devices", 2, "device path"}, c.camera.devices);
  f(IntKey{"camera.width", 0, 16384}, c.camera.width);
  f(IntKey{"camera.height", 0, 16384}, c.camera.height);
  f(NumberKey{"camera.fps", 0, 1000, true}, c.camera.fps);
  f(ChoiceKey{"camera.format", kFormats}, c.camera.format);
  f(TextKey{"camera.calibration"}, c.camera.calibration);
  f(ChoiceKey{"synth.background", kBackgrounds}, c.synth.background);
  f(ChoiceKey{"synth.poses", kPoses}, c.synth.poses);
  f(IntKey{"synth.seed", 0, INT64_MAX}, c.synth.seed);
  f(ChoiceKey{"stereo.method", kMethods}, c.stereo.method);
  f(ChoiceKey{"stereo.aggregation", kAggregations}, c.stereo.aggregation);
  f(IntKey{"stereo.threads", 1, 64}, c.stereo.threads);
  f(IntKey{"stereo.edge_step", 0, 255}, c.stereo.edge_step);
  f(NumberKey{"stereo.alpha", 0, kMaxPull}, c.stereo.alpha);
  f(NumberKey{"stereo.beta", 0, kMaxPull}, c.stereo.beta);
  f(NumberKey{"stereo.hold", 0, kMaxPull}, c.stereo.hold);
  f(NumberKey{"stereo.min_support", 0, kMaxPull}, c.stereo.min_support);
  f(ChoiceKey{"tracking.tracker", kTrackers}, c.tracking.tracker);
  f(ChoiceKey{"tracking.hand", kHands}, c.tracking.hand);
  f(TextKey{"tracking.profile"}, c.tracking.profile);
  f(ChoiceKey{"link.transport", kTransports}, c.link.transport);
  f(TextKey{"link.device"}, c.link.device);
  f(IntKey{"link.baud", 50, 16'000'000}, c.link.baud);
  f(FlagKey{"link.rtscts"}, c.link.rtscts);
  f(TextKey{"link.host"}, c.link.host);
  f(IntKey{"link.port", 1, 65535}, c.link.port);
  f(TextKey{"link.path"}, c.link.path);
  f(TextKey{"output.overlay"}, c.output.overlay);
  f(IntKey{"output.overlay_frame", -1, 1'000'000'000}, c.output.overlay_frame);
  f(FlagKey{"system.lock_memory"}, c.system.lock_memory);
  f(IntListKey{"system.cpus", 0, 1023}, c.system.cpus);
  f(IntListKey{"system.worker_cpus", 0, 1023}, c.system.worker_cpus);
  f(IntKey{"system.realtime_priority", 0, 99}, c.system.realtime_priority);
  f(NumberKey{"system.memory_limit_mib", 0, 1e6}, c.system.memory_limit_mib);
}

// "where: key: what" as an sh::Error.
[[noreturn]] void fail(const std::string& where, std::string_view key, const std::string& what);

// Each throws naming `where` and the key when the value is out of the key's range, not one
// of its choices, or (text) holds a NUL.
void check(const IntKey& key, std::int64_t value, const std::string& where);
void check(const NumberKey& key, double value, const std::string& where);
void check(const ChoiceKey& key, const std::string& value, const std::string& where);
void check(const TextKey& key, const std::string& value, const std::string& where);
void check(const FlagKey& key, bool value, const std::string& where);
void check(const ListKey& key, const std::vector<std::string>& value, const std::string& where);
void check(const IntListKey& key, const std::vector<std::int64_t>& value, const std::string& where);

// " (did you mean 'stereo.threads'?)" for a name near a known key (or, with `section`, a
// known section); empty when none is near.
std::string nearest_known(std::string_view name, bool section);
bool is_section(std::string_view name);

// The shortest text that reads back to `v`, as TOML writes a float.
std::string number_text(double v);

// The generated board defaults (CMake fills them in from board/<name>.cmake).
std::string_view board_defaults_toml();

}  // namespace sh::config
