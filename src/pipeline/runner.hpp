#pragma once
#include <atomic>
#include <cstdint>
#include <span>

#include "input/stereo_source.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "pipeline/pose_sink.hpp"

namespace sh {

// The frame loop that the main job, the replay and the device share: up to `frames`
// frames (0: no limit) of `source` through `pipeline`, each outcome to every sink in
// order; a stale frame reaches the sinks without being processed again (FrameOutcome).
// When `stop` is set (by a signal's handler) the loop ends after the frame in hand.
// Returns the number of frames run, stale ones included. Allocates nothing per frame itself.
std::int64_t run_frames(StereoSource& source, HandPipeline& pipeline, std::int64_t frames,
                        std::span<PoseSink* const> sinks, const std::atomic<bool>* stop = nullptr);

}  // namespace sh
