#pragma once
#include <functional>
#include <string>

#include "input/stereo_source.hpp"
#include "skin/skin_model.hpp"

namespace sh {

// The paper's training phase over up to `frames` frames of a source with a waving hand:
// background subtraction, then the skin model. `name` says in the error what showed no
// moving hand. `on_foreground`, where given, sees each frame's foreground mask (for
// scoring it against ground truth).
using ForegroundObserver = std::function<void(const StereoFrame& frame, const ImageU8& foreground)>;
SkinModel train_skin_model(StereoSource& source, int frames, const std::string& name,
                           const ForegroundObserver& on_foreground = {});

}  // namespace sh
