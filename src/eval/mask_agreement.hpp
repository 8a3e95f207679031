#pragma once
#include <cstddef>

#include "image/image.hpp"

namespace sh {

// A mask against its ground truth, pixel counts.
struct MaskAgreement {
  long tp = 0;
  long fp = 0;
  long fn = 0;

  void add(const ImageU8& mask, const ImageU8& truth) {
    for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
      const bool m = mask.pixels[i];
      const bool t = truth.pixels[i];
      tp += m && t;
      fp += m && !t;
      fn += !m && t;
    }
  }
  double f1() const { return tp ? 2.0 * tp / (2.0 * tp + fp + fn) : 0.0; }
  double iou() const { return tp ? static_cast<double>(tp) / (tp + fp + fn) : 0.0; }
  double precision() const { return tp ? static_cast<double>(tp) / (tp + fp) : 0.0; }
  double recall() const { return tp ? static_cast<double>(tp) / (tp + fn) : 0.0; }
};

}  // namespace sh
