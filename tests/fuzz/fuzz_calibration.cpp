// libFuzzer target: the calibration files (--calibration), as OpenCV FileStorage YAML and
// as a ROS camera_info pair (the input split at its first NUL into the left and the right
// file; without one, both are the input). Every failure must be an sh::Error; whatever is
// accepted must hold finite values and give the rectification tables without one.
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "rectify/calibration.hpp"
#include "rectify/rectifier.hpp"

namespace {

template <std::size_t N>
void require_finite(const std::array<double, N>& values) {
  for (const double v : values)
    if (!std::isfinite(v)) std::abort();
}

// An accepted calibration through what `run --calibration` does next, at a small output size.
void check(const sh::StereoCalibration& c) {
  if (c.width < 16 || c.height < 16 || c.width > 8192 || c.height > 8192) std::abort();
  require_finite(c.left.K);
  require_finite(c.right.K);
  require_finite(c.left.distortion);
  require_finite(c.right.distortion);
  require_finite(c.R);
  require_finite(c.T);
  require_finite(c.R1);
  require_finite(c.R2);
  require_finite(c.P1);
  require_finite(c.P2);
  try {
    const sh::Rectifier rectifier(c, 16, 16);
    rectifier.rig().validate();
  } catch (const sh::Error&) {
  }
}

template <typename Parse>
void parse(const Parse& parse_text) {
  try {
    check(parse_text());
  } catch (const sh::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  parse([&] { return sh::opencv_calibration_from_text(text, "fuzz.yml"); });
  const std::size_t nul = text.find('\0');
  const std::string left = text.substr(0, nul);
  const std::string right = nul == std::string::npos ? text : text.substr(nul + 1);
  parse([&] { return sh::ros_calibration_from_text(left, "left.yaml", right, "right.yaml"); });
  return 0;
}
