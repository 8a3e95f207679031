#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "image/image.hpp"

// MJPEG frames to RGB through libjpeg-turbo, into an image sized by the caller at start-up.
namespace sh::platform {

class MjpegDecoder {
 public:
  MjpegDecoder();
  ~MjpegDecoder();
  MjpegDecoder(const MjpegDecoder&) = delete;
  MjpegDecoder& operator=(const MjpegDecoder&) = delete;
  // Decodes `jpeg` into `rgb` (3 channels, already its size). False, with error(), when
  // the data is no JPEG of that size.
  bool decode(const std::uint8_t* jpeg, std::size_t bytes, ImageU8& rgb);
  const std::string& error() const { return error_; }

 private:
  void* handle_;
  std::string error_;
};

}  // namespace sh::platform
