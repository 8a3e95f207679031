#pragma once
#include "image/image.hpp"

namespace sh {

// How much texture the two views share on a region, as stereo sees it: both views'
// high-pass (grey minus a Gaussian of sigma 2 px), and per region pixel the best zero-mean
// normalised cross-correlation of 11x11 windows along the row, within +-search px of the
// reference disparity in quarter-pixel steps. Returns the median over every step-th
// region pixel (row order), or -1 if none has its windows inside both images and a
// reference disparity >= 0. Sensor noise is each camera's own and lowers it; the
// surface's texture is shared and raises it. RGB views; throws sh::Error on bad input.
double shared_texture(const ImageU8& left, const ImageU8& right, const ImageU8& region, const ImageF32& disparity,
                      float search = 5, int step = 7);

}  // namespace sh
