#pragma once
#include <functional>
#include <string>

#include "core/thread_pool.hpp"
#include "synth/synth_source.hpp"

namespace sh::synth {

// Writes a synthetic sequence in the STB layout under `root` (images/SEQ, labels/SEQ_*.mat;
// see input/stb.hpp for the extra ground-truth files). Frames are rendered in parallel on
// the pool, one renderer per worker; `progress` hears the number of frames done.
void write_sequence(const SynthOptions& options, const std::string& root, ThreadPool& pool,
                    const std::function<void(int done)>& progress);

}  // namespace sh::synth
