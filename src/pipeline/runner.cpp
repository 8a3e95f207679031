#include "pipeline/runner.hpp"

#include <chrono>

namespace sh {

int run_frames(StereoSource& source, HandPipeline& pipeline, int frames, std::span<PoseSink* const> sinks) {
  const double image_area = Rect::whole(source.width(), source.height()).area();
  int done = 0;
  for (; done < frames; ++done) {
    const StereoFrame* f = source.next();
    if (!f) break;
    // The region and window this frame is matched in, set after the previous one.
    const double stereo_share = pipeline.stereo_region().area() / image_area;
    const int disparities = pipeline.search_window().num_disparities;
    const auto t0 = std::chrono::steady_clock::now();
    const track::TrackResult& r = pipeline.process(f->left, f->right);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const FrameOutcome outcome{
        *f, r, done, seconds, stereo_share, disparities, pipeline.stage_seconds(), source.drops()};
    for (PoseSink* sink : sinks) sink->frame(outcome);
  }
  for (PoseSink* sink : sinks) sink->finish();
  return done;
}

}  // namespace sh
