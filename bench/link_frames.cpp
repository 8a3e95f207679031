// The pose link's per-frame work for instruction counts under qemu-insn: N frames through
// PoseLink into a writer whose port is unplugged (its thread waits in its back-off, so
// the count is the frame loop's: encode, enqueue, the status each second).
// Usage: link_frames N
#include <cstdio>
#include <cstdlib>

#include "link/pose_link.hpp"

int main(int argc, char** argv) {
  using namespace sh;
  const int frames = argc > 1 ? std::atoi(argv[1]) : 1;
  StereoFrame frame;
  track::TrackResult result;
  for (int j = 0; j < 21; ++j) result.smoothed[j] = {10.f * j - 100, -5.f * j, 400 + 1.5f * j};
  link::LinkWriter writer(platform::make_sink("serial:/nonexistent/ttyACM0"));
  link::PoseLink poses(writer, link::make_hello(640, 480, 822.8f, 822.8f, 318.5f, 250.3f, 120.054f));
  for (int n = 0; n < frames; ++n) {
    frame.timestamp_ns = n * 33'333'333LL;
    poses.frame({frame, result, n, 0.03, 0.3, 64, {}});
  }
  std::printf("%d frames, %u dropped\n", frames, writer.dropped());
}
