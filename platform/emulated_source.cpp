#include "platform/emulated_source.hpp"

#include <algorithm>
#include <charconv>

#include "core/error.hpp"

namespace sh::platform {
namespace {

constexpr const char* kForms = "emulated:LAYOUT[,loop=N][,FAULT...], LAYOUT side-by-side or paired";
constexpr int kAwayFrames = 10;                                 // the scene without the hand, played forward and back
constexpr float kHandDropMm = 1000;                             // lowered out of view at any of the scene's distances
constexpr auto kRightOffset = std::chrono::microseconds(3000);  // free-running cameras are not in phase

// BT.601 limited range, the inverse of the capture sources' conversion; U and V from the
// pixel pair's mean.
void rgb_to_yuyv(const std::uint8_t* rgb, int pixels, std::uint8_t* yuyv) {
  const auto luma = [](const std::uint8_t* p) { return ((66 * p[0] + 129 * p[1] + 25 * p[2] + 128) >> 8) + 16; };
  for (int x = 0; x + 1 < pixels; x += 2, rgb += 6, yuyv += 4) {
    const int r = rgb[0] + rgb[3], g = rgb[1] + rgb[4], b = rgb[2] + rgb[5];
    yuyv[0] = static_cast<std::uint8_t>(luma(rgb));
    yuyv[1] = static_cast<std::uint8_t>(std::clamp(((-38 * r - 74 * g + 112 * b + 256) >> 9) + 128, 0, 255));
    yuyv[2] = static_cast<std::uint8_t>(luma(rgb + 3));
    yuyv[3] = static_cast<std::uint8_t>(std::clamp(((112 * r - 94 * g - 18 * b + 256) >> 9) + 128, 0, 255));
  }
}

// One camera's buffer as YUYV: `left`, and `right` beside it when given.
std::vector<std::uint8_t> yuyv_buffer(const ImageU8& left, const ImageU8* right) {
  const int views = right ? 2 : 1;
  const std::size_t row = std::size_t(left.width) * 2 * views;
  std::vector<std::uint8_t> buffer(row * std::size_t(left.height));
  for (int y = 0; y < left.height; ++y) {
    std::uint8_t* out = buffer.data() + std::size_t(y) * row;
    rgb_to_yuyv(left.row(y), left.width, out);
    if (right) rgb_to_yuyv(right->row(y), right->width, out + std::size_t(left.width) * 2);
  }
  return buffer;
}

// `frames` frames of `sequence` into each view's list (one side-by-side view, or two): the
// scene's, or with the hand lowered its `away` list.
void render(const synth::SynthSequence& sequence, int frames, float hand_drop_mm, bool paired,
            std::vector<EmulatedStream::View>& views) {
  const StereoRig& rig = sequence.options().rig;
  synth::Renderer renderer(rig, sequence.options().render);
  synth::RenderedFrame rendered = synth::make_rendered_frame(rig);
  const bool away = hand_drop_mm > 0;
  for (int i = 0; i < frames; ++i) {
    sequence.render(i, renderer, rendered, hand_drop_mm);
    auto& left = away ? views[0].away : views[0].scene;
    if (!paired) {
      left.push_back(yuyv_buffer(rendered.left, &rendered.right));
      continue;
    }
    left.push_back(yuyv_buffer(rendered.left, nullptr));
    (away ? views[1].away : views[1].scene).push_back(yuyv_buffer(rendered.right, nullptr));
  }
}

std::shared_ptr<EmulatedStream> make_stream(const EmulatedOptions& o, const synth::SynthOptions& scene) {
  const StereoRig& rig = scene.rig;
  if (rig.width % 2 != 0)
    throw Error("emulated cameras send YUYV: a view's width must be even; got " + std::to_string(rig.width));
  auto stream = std::make_shared<EmulatedStream>();
  const int width = o.paired ? rig.width : 2 * rig.width;
  stream->format = {kYuyv, width, rig.height, width * 2, o.fps, "emulated", "emulated camera"};
  stream->views.resize(o.paired ? 2 : 1);
  stream->faults = o.faults;
  const synth::SynthSequence sequence(scene);
  render(sequence, std::min(o.loop, scene.frames), 0, o.paired, stream->views);
  const bool hand_leaves =
      std::any_of(o.faults.begin(), o.faults.end(), [](const Fault& f) { return f.kind == FaultKind::hand_away; });
  if (hand_leaves) render(sequence, kAwayFrames, kHandDropMm, o.paired, stream->views);
  return stream;
}

}  // namespace

EmulatedOptions parse_emulated(std::string_view spec) {
  EmulatedOptions o;
  const auto comma = spec.find(',');
  const std::string_view layout = spec.substr(0, comma);
  if (layout != "side-by-side" && layout != "paired")
    throw Error("--input emulated:" + std::string(spec) + ": the layout is side-by-side or paired (" + kForms + ")");
  o.paired = layout == "paired";
  for (std::string_view rest = comma == std::string_view::npos ? "" : spec.substr(comma + 1); !rest.empty();) {
    const auto end = rest.find(',');
    const std::string_view item = rest.substr(0, end);
    rest = end == std::string_view::npos ? "" : rest.substr(end + 1);
    if (item.rfind("loop=", 0) == 0) {
      const std::string_view n = item.substr(5);
      const auto [at, ec] = std::from_chars(n.data(), n.data() + n.size(), o.loop);
      if (ec != std::errc{} || at != n.data() + n.size() || o.loop < 1 || o.loop > 1000)
        throw Error("--input emulated: '" + std::string(item) + "': loop is a number of frames from 1 to 1000");
      continue;
    }
    o.faults.push_back(parse_fault(item));
    if (o.faults.back().kind == FaultKind::step && !o.paired)
      throw Error("--input emulated: '" + std::string(item) + "': a step needs two cameras (emulated:paired)");
  }
  return o;
}

std::unique_ptr<CaptureSource> open_emulated_source(const EmulatedOptions& o, const synth::SynthOptions& scene,
                                                    const CaptureOptions& capture) {
  if (!(o.fps > 0)) throw Error("emulated cameras: the frame rate must be positive");
  const std::shared_ptr<EmulatedStream> stream = make_stream(o, scene);
  const auto camera = [&](int view, const char* name, std::chrono::microseconds offset) {
    return std::make_unique<EmulatedCamera>(stream, view, name, offset);
  };
  if (!o.paired) return std::make_unique<SideBySideSource>(camera(0, "emulated", {}), capture);
  return std::make_unique<PairedSource>(camera(0, "emulated left", {}), camera(1, "emulated right", kRightOffset),
                                        capture);
}

}  // namespace sh::platform
