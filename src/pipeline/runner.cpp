#include "pipeline/runner.hpp"

#include <chrono>

namespace sh {
namespace {

// A fresh frame through the pipeline, timed.
FrameOutcome processed(const StereoFrame& f, HandPipeline& pipeline, std::int64_t number, double image_area,
                       const SourceHealth& health) {
  // The region and window this frame is matched in, set after the previous one.
  const double stereo_share = pipeline.stereo_region().area() / image_area;
  const int disparities = pipeline.search_window().num_disparities;
  const auto t0 = std::chrono::steady_clock::now();
  const track::TrackResult& r = pipeline.process(f.left, f.right);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {f, r, number, seconds, stereo_share, disparities, pipeline.stage_seconds(), health};
}

}  // namespace

std::int64_t run_frames(StereoSource& source, HandPipeline& pipeline, std::int64_t frames,
                        std::span<PoseSink* const> sinks, const std::atomic<bool>* stop) {
  const double image_area = Rect::whole(source.width(), source.height()).area();
  std::int64_t done = 0;
  for (; (frames == 0 || done < frames) && !(stop && *stop); ++done) {
    const StereoFrame* f = source.next();
    if (!f) break;
    // A stale frame is the last one again: its result is the tracker's last.
    const FrameOutcome outcome = f->stale
                                     ? FrameOutcome{*f, pipeline.tracker().result(), done, 0, 0, 0, {}, source.health()}
                                     : processed(*f, pipeline, done, image_area, source.health());
    for (PoseSink* sink : sinks) sink->frame(outcome);
  }
  for (PoseSink* sink : sinks) sink->finish();
  return done;
}

}  // namespace sh
