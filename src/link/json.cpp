#include "link/json.hpp"

#include <chrono>
#include <ctime>

namespace sh::link {
namespace {

const char* hand_name(Hand h) {
  return h == Hand::right ? "right" : "left";
}

const char* state_name(State s) {
  switch (s) {
    case State::tracking: return "tracking";
    case State::lost: return "lost";
    case State::searching: break;
  }
  return "searching";
}

const char* camera_name(Camera c) {
  switch (c) {
    case Camera::streaming: return "streaming";
    case Camera::stalled: return "stalled";
    case Camera::lost: return "lost";
    case Camera::none: break;
  }
  return "none";
}

void write_time(std::FILE* out) {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::fprintf(out, "{\"time\":\"%s.%03dZ\"", text, static_cast<int>(ms));
}

// The names and the camera's trouble are the device's own; anything not printable is escaped.
void write_string(std::FILE* out, std::string_view s) {
  std::fputc('"', out);
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\')
      std::fprintf(out, "\\%c", c);
    else if (u < 0x20)
      std::fprintf(out, "\\u%04x", u);
    else
      std::fputc(c, out);
  }
  std::fputc('"', out);
}

void write_body(std::FILE* out, const Hello& h) {
  std::fprintf(out, ",\"protocol\":%d,\"firmware\":", h.protocol);
  write_string(out, h.firmware.view());
  std::fputs(",\"board\":", out);
  write_string(out, h.board.view());
  std::fprintf(out, ",\"width\":%d,\"height\":%d,\"fx\":%.9g,\"fy\":%.9g,\"cx\":%.9g,\"cy\":%.9g,\"baseline_mm\":%.9g",
               h.width, h.height, h.fx, h.fy, h.cx, h.cy, h.baseline_mm);
}

void write_body(std::FILE* out, const HandPose& h) {
  std::fputs(",\"joints\":[", out);
  for (int j = 0; j < kJoints; ++j) {
    const auto& p = h.joints_mm[j];
    std::fprintf(out, "%s[%.1f,%.1f,%.1f]", j ? "," : "", p[0], p[1], p[2]);
  }
  std::fputs("],\"pose\":[", out);
  for (int i = 0; i < kPoseParams; ++i) std::fprintf(out, i < 3 ? "%s%.1f" : "%s%.4f", i ? "," : "", h.pose[i]);
  std::fprintf(out, "],\"size\":%.4f,\"hand\":\"%s\",\"state\":\"%s\",\"confidence\":%.4f,\"latency_us\":%u", h.size,
               hand_name(h.hand), state_name(h.state), h.confidence, h.latency_us);
}

void write_body(std::FILE* out, const Status& s) {
  std::fprintf(out,
               ",\"frames_in\":%u,\"frames_out\":%u,\"dropped_camera\":%u,\"dropped_pairing\":%u,"
               "\"dropped_link\":%u,\"tracking_losses\":%u,\"link_drops\":%u,\"latency_us\":{",
               s.frames_in, s.frames_out, s.dropped_camera, s.dropped_pairing, s.dropped_link, s.tracking_losses,
               s.link_drops);
  static constexpr const char* stages[kStages] = {"skin", "stereo", "segment", "track", "frame"};
  for (int i = 0; i < kStages; ++i)
    std::fprintf(out, "%s\"%s\":[%u,%u]", i ? "," : "", stages[i], s.latency[i].p50_us, s.latency[i].max_us);
  if (s.cpu_temp_c)
    std::fprintf(out, "},\"cpu_temp_c\":%.2f", *s.cpu_temp_c);
  else
    std::fputs("},\"cpu_temp_c\":null", out);
  static constexpr const char* profiles[] = {"ready", "training", "untrained"};
  std::fprintf(out,
               ",\"camera\":\"%s\",\"camera_losses\":%u,\"camera_reopens\":%u,\"profile\":\"%s\","
               "\"commands_taken\":%u,\"commands_refused\":%u,\"camera_trouble\":",
               camera_name(s.camera), s.camera_losses, s.camera_reopens, profiles[static_cast<int>(s.profile)],
               s.commands_taken, s.commands_refused);
  write_string(out, s.camera_trouble.view());
}

void write_body(std::FILE* out, const Command& c) {
  std::fprintf(out, ",\"command\":\"%s\"", command_name(c.code));
}

}  // namespace

void write_json(std::FILE* out, const Message& m, int gap, const DecoderCounts& counts) {
  static constexpr const char* types[] = {"hello", "hand", "status", "command"};
  write_time(out);
  std::fprintf(out, ",\"type\":\"%s\",\"seq\":%u,\"t_us\":%llu,\"gap\":%d", types[m.body.index()], m.seq,
               static_cast<unsigned long long>(m.t_us), gap);
  std::visit([&](const auto& b) { write_body(out, b); }, m.body);
  std::fprintf(out, ",\"crc_errors\":%llu,\"malformed\":%llu,\"skipped\":%llu,\"gaps\":%llu}\n",
               static_cast<unsigned long long>(counts.crc_errors), static_cast<unsigned long long>(counts.malformed),
               static_cast<unsigned long long>(counts.skipped), static_cast<unsigned long long>(counts.gaps));
}

}  // namespace sh::link
