// A build without libcamera (STEREOHAND_LIBCAMERA=OFF): its cameras are named, not opened.
#include "core/error.hpp"
#include "platform/libcamera_device.hpp"

namespace sh::platform {

namespace {
constexpr const char* kAbsent = "this build has no libcamera (configured with STEREOHAND_LIBCAMERA=OFF)";
}

LibcameraList list_libcameras() {
  return {"", {}, kAbsent};
}

std::unique_ptr<CaptureSource> open_libcamera_source(std::string_view cameras, std::uint32_t, int, int, double,
                                                     const CaptureOptions&) {
  throw Error("libcamera:" + std::string(cameras) + ": " + kAbsent);
}

}  // namespace sh::platform
