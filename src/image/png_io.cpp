#include "image/png_io.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "core/error.hpp"
#include "simd/colour.hpp"

namespace sh {
namespace {

constexpr png_uint_32 kMaxSide = 16384;

struct Message {
  char text[256] = "";
};

void on_error(png_structp png, png_const_charp msg) {
  auto* m = static_cast<Message*>(png_get_error_ptr(png));
  std::snprintf(m->text, sizeof m->text, "%s", msg);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

struct Decoded {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  unsigned char* data = nullptr;  // malloc'ed, rows of width * channels * bit_depth / 8
};

// Only C objects live across setjmp here; the C++ side copies the result afterwards.
bool decode(std::FILE* file, Decoded* out, Message* msg) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, msg, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  unsigned char* volatile data = nullptr;
  png_bytep* volatile rows = nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    std::free(data);
    std::free(rows);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_user_limits(png, kMaxSide, kMaxSide);
  png_init_io(png, file);
  png_read_info(png, info);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  png_set_tRNS_to_alpha(png);
  png_set_strip_alpha(png);
  if (depth == 16) png_set_swap(png);
  png_read_update_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  data = static_cast<unsigned char*>(std::malloc(row_bytes * h));
  rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * h));
  if (!data || !rows) png_error(png, "out of memory");
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = data + y * row_bytes;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
  out->channels = png_get_channels(png, info);
  out->bit_depth = png_get_bit_depth(png, info);
  out->data = data;
  std::free(rows);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_file(const std::string& path, const char* mode) {
  File f(std::fopen(path.c_str(), mode));
  if (!f) throw Error("cannot open '" + path + "': " + std::strerror(errno));
  return f;
}

struct FreeDeleter {
  void operator()(unsigned char* p) const { std::free(p); }
};

struct Loaded {
  Decoded info;
  std::unique_ptr<unsigned char, FreeDeleter> data;
};

Loaded load(const std::string& path) {
  File f = open_file(path, "rb");
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw Error("'" + path + "' is not a PNG file");
  std::rewind(f.get());
  Loaded l;
  Message msg;
  if (!decode(f.get(), &l.info, &msg))
    throw Error("cannot read PNG '" + path + "': " + (msg.text[0] ? msg.text : "libpng failed"));
  l.data.reset(l.info.data);
  return l;
}

void write(const std::string& path, int width, int height, int channels, int bit_depth, const unsigned char* data) {
  if (width <= 0 || height <= 0) throw Error("cannot write '" + path + "': empty image");
  File f = open_file(path, "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("cannot write PNG '" + path + "'");
  }
  png_init_io(png, f.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  // One fixed filter: adaptive filtering costs a third more time for little gain here.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  const std::size_t row_bytes = static_cast<std::size_t>(width) * channels * bit_depth / 8;
  for (int y = 0; y < height; ++y) png_write_row(png, const_cast<png_bytep>(data + y * row_bytes));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(f.get()) != 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
}

}  // namespace

ImageU8 read_png_rgb(const std::string& path) {
  Loaded l = load(path);
  const Decoded& d = l.info;
  ImageU8 out(d.width, d.height, 3);
  const std::size_t n = static_cast<std::size_t>(d.width) * d.height;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const int src_c = d.channels == 3 ? c : 0;
      const std::size_t at = i * d.channels + src_c;
      out.pixels[i * 3 + c] = d.bit_depth == 16
                                  ? static_cast<std::uint8_t>(reinterpret_cast<const std::uint16_t*>(d.data)[at] >> 8)
                                  : d.data[at];
    }
  return out;
}

ImageU8 read_png_grey(const std::string& path) {
  Loaded l = load(path);
  const Decoded& d = l.info;
  if (d.bit_depth == 16) throw Error("'" + path + "' is a 16-bit PNG; expected 8-bit");
  ImageU8 out(d.width, d.height, 1);
  const std::size_t n = static_cast<std::size_t>(d.width) * d.height;
  if (d.channels == 3)
    simd::rgb_to_grey_neon(d.data, static_cast<int>(n), out.pixels.data());
  else
    std::memcpy(out.pixels.data(), d.data, n);
  return out;
}

ImageU16 read_png_u16(const std::string& path) {
  Loaded l = load(path);
  const Decoded& d = l.info;
  if (d.bit_depth != 16 || d.channels != 1) throw Error("'" + path + "' is not a 16-bit grey PNG");
  ImageU16 out(d.width, d.height, 1);
  std::memcpy(out.pixels.data(), d.data, out.pixels.size() * sizeof(std::uint16_t));
  return out;
}

void write_png(const std::string& path, const ImageU8& image) {
  if (image.channels != 1 && image.channels != 3) throw Error("cannot write '" + path + "': 1 or 3 channels expected");
  write(path, image.width, image.height, image.channels, 8, image.pixels.data());
}

void write_png(const std::string& path, const ImageU16& image) {
  if (image.channels != 1) throw Error("cannot write '" + path + "': 16-bit PNGs are grey");
  write(path, image.width, image.height, 1, 16, reinterpret_cast<const unsigned char*>(image.pixels.data()));
}

}  // namespace sh
