#pragma once
#include <string>

#include "image/image.hpp"

namespace sh {

// PNG files through libpng. Pixel values are taken as stored (no gamma conversion), so
// masks and ground-truth disparities keep their exact values. Errors throw sh::Error
// naming the file and the problem.
ImageU8 read_png_rgb(const std::string& path);                   // any PNG -> 8-bit RGB
ImageU8 read_png_grey(const std::string& path);                  // any PNG -> 8-bit grey (luma if colour)
ImageU16 read_png_u16(const std::string& path);                  // 16-bit grey PNG, values as stored
void write_png(const std::string& path, const ImageU8& image);   // 1 or 3 channels
void write_png(const std::string& path, const ImageU16& image);  // 1 channel, 16 bit

}  // namespace sh
