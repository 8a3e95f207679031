#pragma once
#include <span>

#include "input/stereo_source.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "pipeline/pose_sink.hpp"

namespace sh {

// The frame loop that the main job, the replay and the device share: up to `frames`
// frames of `source` through `pipeline`, each outcome to every sink in order; a stale
// frame reaches the sinks without being processed again (FrameOutcome). Returns the number
// of frames run, stale ones included. Allocates nothing per frame itself.
int run_frames(StereoSource& source, HandPipeline& pipeline, int frames, std::span<PoseSink* const> sinks);

}  // namespace sh
