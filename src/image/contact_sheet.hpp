#pragma once
#include <algorithm>
#include <cstdint>

#include "image/image.hpp"

namespace sh {

// Building blocks for contact sheets and figures (host-side tools).
inline ImageU8 grey_to_rgb(const ImageU8& grey) {
  ImageU8 out(grey.width, grey.height, 3);
  for (std::size_t i = 0; i < grey.pixels.size(); ++i)
    out.pixels[3 * i] = out.pixels[3 * i + 1] = out.pixels[3 * i + 2] = grey.pixels[i];
  return out;
}

// Half the width and height, each output pixel the rounded mean of a 2x2 block.
inline ImageU8 half_size(const ImageU8& in) {
  ImageU8 out(in.width / 2, in.height / 2, in.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < in.channels; ++c)
        out.at(x, y, c) = static_cast<std::uint8_t>((in.at(2 * x, 2 * y, c) + in.at(2 * x + 1, 2 * y, c) +
                                                     in.at(2 * x, 2 * y + 1, c) + in.at(2 * x + 1, 2 * y + 1, c) + 2) /
                                                    4);
  return out;
}

// Copies an RGB tile into an RGB sheet with its top left corner at (x0, y0).
inline void paste(ImageU8& sheet, const ImageU8& tile, int x0, int y0) {
  for (int y = 0; y < tile.height; ++y) std::copy_n(tile.row(y), tile.stride(), sheet.row(y0 + y) + 3 * x0);
}

}  // namespace sh
