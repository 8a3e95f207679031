// The keys' ranges and choices, the rules between keys, and the nearest key to a typo.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

#include "config/schema.hpp"
#include "core/error.hpp"

namespace sh::config {
namespace {

std::string_view section_of(std::string_view key) {
  return key.substr(0, key.find('.'));
}
std::string_view name_of(std::string_view key) {
  return key.substr(key.find('.') + 1);
}

std::string joined(std::span<const std::string_view> items) {
  std::string out;
  for (std::string_view item : items) out += (out.empty() ? "" : ", ") + std::string(item);
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t replaced = diagonal + (a[i - 1] != b[j - 1]);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, replaced});
    }
  }
  return row[b.size()];
}

std::vector<std::string_view> known_names(bool sections) {
  std::vector<std::string_view> names;
  Config unused;
  visit_keys(unused, [&](const auto& key, auto&) {
    const std::string_view name = sections ? section_of(key.name) : key.name;
    if (names.empty() || names.back() != name) names.push_back(name);
  });
  return names;
}

const std::string& origin(const Configured& c, std::string_view key) {
  static const std::string unknown = "(no origin)";
  const auto at = c.origins.find(key);
  return at == c.origins.end() ? unknown : at->second;
}

void fail_at(const Configured& c, std::string_view key, const std::string& what) {
  fail(origin(c, key), key, what);
}

bool is_camera(const std::string& source) {
  return source == "v4l2" || source == "libcamera";
}

void check_input(const Configured& c) {
  const Config& k = c.config;
  const std::string quoted = "'" + k.input.source + "'";
  if (is_camera(k.input.source) && k.camera.devices.empty())
    fail_at(c, "input.source", quoted + " needs camera.devices: one side-by-side camera, or two (left, right)");
  if (k.input.source == "stb" && k.input.sequence.empty())
    fail_at(c, "input.source", quoted + " needs input.sequence, the folder ROOT/images/SEQ");
  if (k.input.source == "emulated" && k.input.emulated.empty())
    fail_at(c, "input.source", quoted + " needs input.emulated: side-by-side or paired, and its faults");
  if ((k.camera.width == 0) != (k.camera.height == 0))
    fail_at(c, k.camera.width == 0 ? "camera.height" : "camera.width",
            "camera.width and camera.height are both set, or both 0 (the input's usual size)");
}

void check_link(const Configured& c) {
  const Config::Link& link = c.config.link;
  const auto needs = [&](std::string_view key, const std::string& value) {
    if (value.empty()) fail_at(c, "link.transport", "'" + link.transport + "' needs " + std::string(key));
  };
  if (link.transport == "serial") {
    needs("link.device", link.device);
    if (link.device.find(',') != std::string::npos)
      fail_at(c, "link.device", "a serial port path cannot hold a comma (the --link form separates options with one)");
  }
  if (link.transport == "udp") needs("link.host", link.host);
  if (link.transport == "file") needs("link.path", link.path);
}

}  // namespace

void fail(const std::string& where, std::string_view key, const std::string& what) {
  throw Error(where + ": " + std::string(key) + ": " + what);
}

void check(const IntKey& key, std::int64_t value, const std::string& where) {
  if (value < key.lo || value > key.hi)
    fail(where, key.name,
         std::to_string(value) + " is out of range [" + std::to_string(key.lo) + ", " + std::to_string(key.hi) + "]");
}

void check(const NumberKey& key, double value, const std::string& where) {
  const bool low = key.above_lo ? !(value > key.lo) : !(value >= key.lo);
  if (low || !(value <= key.hi))
    fail(where, key.name,
         number_text(value) + " is out of range " + (key.above_lo ? "(" : "[") + number_text(key.lo) + ", " +
             number_text(key.hi) + "]");
}

void check(const ChoiceKey& key, const std::string& value, const std::string& where) {
  if (std::find(key.choices.begin(), key.choices.end(), value) == key.choices.end())
    fail(where, key.name,
         "unknown " + std::string(name_of(key.name)) + " '" + value + "', expected one of " + joined(key.choices));
}

void check(const TextKey& key, const std::string& value, const std::string& where) {
  if (value.find('\0') != std::string::npos) fail(where, key.name, "holds a NUL character");
}

void check(const FlagKey&, bool, const std::string&) {}

void check(const ListKey& key, const std::vector<std::string>& value, const std::string& where) {
  const std::string item(key.item);
  if (value.size() > key.max_items)
    fail(where, key.name,
         "at most " + std::to_string(key.max_items) + " " + item + "s, got " + std::to_string(value.size()));
  for (const std::string& v : value) {
    if (v.empty()) fail(where, key.name, "a " + item + " is empty");
    if (v.find_first_of(std::string_view(",\0", 2)) != std::string::npos)
      fail(where, key.name, "a " + item + " cannot hold a comma or a NUL ('" + v + "')");
  }
}

void check(const IntListKey& key, const std::vector<std::int64_t>& value, const std::string& where) {
  for (const std::int64_t v : value) check(IntKey{key.name, key.lo, key.hi}, v, where);
}

std::string nearest_known(std::string_view name, bool section) {
  const std::vector<std::string_view> names = known_names(section);
  if (!section)
    for (std::string_view known : names)
      if (name_of(known) == name_of(name)) return " (did you mean '" + std::string(known) + "'?)";
  std::string_view best;
  std::size_t best_distance = std::max<std::size_t>(1, name.size() / 3) + 1;
  for (std::string_view known : names)
    if (const std::size_t d = edit_distance(name, known); d < best_distance) {
      best = known;
      best_distance = d;
    }
  return best.empty() ? "" : " (did you mean '" + std::string(best) + "'?)";
}

bool is_section(std::string_view name) {
  const std::vector<std::string_view> sections = known_names(true);
  return std::find(sections.begin(), sections.end(), name) != sections.end();
}

std::string number_text(double v) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  std::string out(text, ec == std::errc{} ? end : text);
  if (std::isfinite(v) && out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}

void validate(const Configured& c) {
  visit_keys(c.config, [&](const auto& key, const auto& value) { check(key, value, origin(c, key.name)); });
  check_input(c);
  check_link(c);
}

void check_files_exist(const Configured& c) {
  const Config::Camera& camera = c.config.camera;
  if (!is_camera(c.config.input.source) || camera.calibration.empty()) return;
  std::string_view files = camera.calibration;
  for (std::size_t at = 0; at != std::string_view::npos;) {
    const std::size_t comma = files.find(',', at);
    const std::string file(files.substr(at, comma == std::string_view::npos ? comma : comma - at));
    std::error_code ec;
    if (!std::filesystem::exists(file, ec))
      fail_at(
          c, "camera.calibration",
          "'" + file + "' does not exist (stereohand-lab calibrate makes one; calibration = \"\" runs unrectified)");
    at = comma == std::string_view::npos ? comma : comma + 1;
  }
}

std::optional<std::string> file_to_read(const std::string& given, const std::string& fallback) {
  if (!given.empty()) return given;
  std::error_code ec;
  if (std::filesystem::exists(fallback, ec)) return fallback;
  return std::nullopt;
}

}  // namespace sh::config
