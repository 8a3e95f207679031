#include "platform/mjpeg_decoder.hpp"

#include <turbojpeg.h>

#include "core/error.hpp"

namespace sh::platform {

MjpegDecoder::MjpegDecoder() : handle_(tjInitDecompress()) {
  if (!handle_) throw Error(std::string("libjpeg-turbo: ") + tjGetErrorStr2(nullptr));
}

MjpegDecoder::~MjpegDecoder() {
  tjDestroy(handle_);
}

bool MjpegDecoder::decode(const std::uint8_t* jpeg, std::size_t bytes, ImageU8& rgb) {
  int width = 0, height = 0, subsampling = 0, colourspace = 0;
  if (tjDecompressHeader3(handle_, jpeg, static_cast<unsigned long>(bytes), &width, &height, &subsampling,
                          &colourspace) != 0 ||
      width != rgb.width || height != rgb.height) {
    error_ = width == 0 ? std::string("no JPEG header: ") + tjGetErrorStr2(handle_)
                        : "a JPEG of " + std::to_string(width) + "x" + std::to_string(height) + " in a " +
                              std::to_string(rgb.width) + "x" + std::to_string(rgb.height) + " stream";
    return false;
  }
  if (tjDecompress2(handle_, jpeg, static_cast<unsigned long>(bytes), rgb.pixels.data(), rgb.width,
                    static_cast<int>(rgb.stride()), rgb.height, TJPF_RGB, 0) != 0 &&
      tjGetErrorCode(handle_) == TJERR_FATAL) {
    error_ = std::string("JPEG decode: ") + tjGetErrorStr2(handle_);
    return false;
  }
  return true;  // a warning (a truncated frame) still fills the image
}

}  // namespace sh::platform
