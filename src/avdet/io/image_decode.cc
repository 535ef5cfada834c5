#include "avdet/io/image_decode.h"

// clang-format off
#include <cstddef>
#include <algorithm>
#include <cstdio>  // jpeglib.h needs FILE and size_t first
#include <jpeglib.h>
#include <jerror.h>
// clang-format on
#include <png.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <memory>
#include <fstream>
#include <iterator>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/io/image_size.h"
#include "avdet/io/input_file.h"

// libjpeg and libpng report errors through callbacks that must not return;
// they leave by longjmp back to the function that called into the library.
// Those functions (the *Header and *Pixels steps below) hold only trivially
// destructible locals; everything with a destructor (the cv::Mat, the row
// pointers, the file) lives in DecodeImage, which calls them and throws the
// InputError once they have returned.

namespace avdet {
namespace {

constexpr size_t kMessageSize = 256;
constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

void CopyMessage(char* dst, const char* src) {
  std::strncpy(dst, src, kMessageSize - 1);
  dst[kMessageSize - 1] = '\0';
}

// A regular file opened for reading, closed on every path.
class File {
 public:
  explicit File(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    struct stat st {};
    if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      if (fd >= 0) ::close(fd);
      OpenInputFile(path, "an image", /*binary=*/true);  // throws its message for what is not a file
      throw InputError(path, "", "expected an image file");
    }
    file_ = ::fdopen(fd, "rb");
    if (file_ == nullptr) {
      ::close(fd);
      throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
    }
  }
  ~File() { std::fclose(file_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  FILE* get() const { return file_; }

 private:
  FILE* file_ = nullptr;
};

// ---- JPEG ----

struct JpegContext {
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr error;
  std::jmp_buf jump;
  bool created = false;
  int code = 0;  // libjpeg's message code of the failure
  char message[kMessageSize > JMSG_LENGTH_MAX ? kMessageSize : JMSG_LENGTH_MAX] = {};
};

JpegContext* ContextOf(j_common_ptr cinfo) { return static_cast<JpegContext*>(cinfo->client_data); }

[[noreturn]] void JpegErrorExit(j_common_ptr cinfo) {
  JpegContext* ctx = ContextOf(cinfo);
  ctx->code = cinfo->err->msg_code;
  (*cinfo->err->format_message)(cinfo, ctx->message);
  std::longjmp(ctx->jump, 1);
}

// The warnings after which the pixels are not those the file was written
// with (see the header).
bool LosesPixels(int code) {
  switch (code) {
    case JWRN_JPEG_EOF:
    case JWRN_HIT_MARKER:
    case JWRN_MUST_RESYNC:
    case JWRN_HUFF_BAD_CODE:
    case JWRN_ARITH_BAD_CODE:
    case JWRN_BOGUS_PROGRESSION:
    case JWRN_NOT_SEQUENTIAL:
    case JWRN_TOO_MUCH_DATA:
      return true;
    default:
      return false;
  }
}

void JpegEmitMessage(j_common_ptr cinfo, int level) {
  if (level < 0 && LosesPixels(cinfo->err->msg_code)) JpegErrorExit(cinfo);
}
void JpegOutputMessage(j_common_ptr) {}

// Reads the header and sets the output format; false with ctx.message.
bool JpegHeader(JpegContext& ctx, FILE* file, bool color) {
  ctx.cinfo.err = jpeg_std_error(&ctx.error);
  ctx.error.error_exit = JpegErrorExit;
  ctx.error.emit_message = JpegEmitMessage;
  ctx.error.output_message = JpegOutputMessage;
  ctx.cinfo.client_data = &ctx;
  if (setjmp(ctx.jump)) return false;
  jpeg_create_decompress(&ctx.cinfo);
  ctx.created = true;
  jpeg_stdio_src(&ctx.cinfo, file);
  jpeg_save_markers(&ctx.cinfo, JPEG_APP0 + 1, 0xFFFF);
  jpeg_read_header(&ctx.cinfo, TRUE);
  const bool grey = ctx.cinfo.jpeg_color_space == JCS_GRAYSCALE;
  ctx.cinfo.out_color_space = grey && !color ? JCS_GRAYSCALE : JCS_EXT_BGR;
  return true;
}

bool JpegPixels(JpegContext& ctx, unsigned char* data, size_t step) {
  if (setjmp(ctx.jump)) return false;
  jpeg_start_decompress(&ctx.cinfo);
  while (ctx.cinfo.output_scanline < ctx.cinfo.output_height) {
    JSAMPROW row = data + step * ctx.cinfo.output_scanline;
    jpeg_read_scanlines(&ctx.cinfo, &row, 1);
  }
  jpeg_finish_decompress(&ctx.cinfo);
  return true;
}

int JpegOrientation(const jpeg_decompress_struct& cinfo) {
  for (jpeg_saved_marker_ptr m = cinfo.marker_list; m != nullptr; m = m->next) {
    if (m->marker == JPEG_APP0 + 1 && m->data_length >= 6 && std::memcmp(m->data, "Exif\0\0", 6) == 0) {
      return ExifOrientation(m->data, m->data_length);
    }
  }
  return 1;
}

// The EXIF orientation applied as OpenCV's imread applies it.
cv::Mat Orient(const cv::Mat& image, int orientation) {
  cv::Mat out;
  switch (orientation) {
    case 2: cv::flip(image, out, 1); return out;
    case 3: cv::flip(image, out, -1); return out;
    case 4: cv::flip(image, out, 0); return out;
    case 5: cv::transpose(image, out); return out;
    case 6: cv::transpose(image, out); cv::flip(out, out, 1); return out;
    case 7: cv::transpose(image, out); cv::flip(out, out, -1); return out;
    case 8: cv::transpose(image, out); cv::flip(out, out, 0); return out;
    default: return image;
  }
}

struct JpegGuard {
  JpegContext& ctx;
  ~JpegGuard() {
    if (ctx.created) jpeg_destroy_decompress(&ctx.cinfo);
  }
};

std::string JpegProblem(const JpegContext& ctx) {
  if (ctx.code == JWRN_JPEG_EOF) return std::string("the JPEG is truncated (libjpeg: ") + ctx.message + ")";
  return std::string("corrupt JPEG (libjpeg: ") + ctx.message + ")";
}

cv::Mat Fallback(const std::string& path, ImageDecodeMode mode);

void CheckPixels(const std::string& path, unsigned long width, unsigned long height, int64_t max_pixels) {
  const std::string problem = ImagePixelsProblem(static_cast<int64_t>(std::min<unsigned long>(width, INT64_MAX)),
                                                 static_cast<int64_t>(std::min<unsigned long>(height, INT64_MAX)),
                                                 max_pixels);
  if (!problem.empty()) throw InputError(path, "", problem);
}

cv::Mat DecodeJpeg(const std::string& path, FILE* file, ImageDecodeMode mode, int64_t max_pixels) {
  auto ctx = std::make_unique<JpegContext>();
  JpegGuard guard{*ctx};
  const bool color = mode == ImageDecodeMode::kColor;
  if (!JpegHeader(*ctx, file, color)) throw InputError(path, "", JpegProblem(*ctx));
  if (ctx->cinfo.jpeg_color_space == JCS_CMYK || ctx->cinfo.jpeg_color_space == JCS_YCCK) {
    CheckPixels(path, ctx->cinfo.image_width, ctx->cinfo.image_height, max_pixels);
    return Fallback(path, mode);
  }
  CheckPixels(path, ctx->cinfo.image_width, ctx->cinfo.image_height, max_pixels);
  // Before decoding: the saved markers are freed with the image's memory.
  const int orientation = color ? JpegOrientation(ctx->cinfo) : 1;
  cv::Mat image(static_cast<int>(ctx->cinfo.image_height), static_cast<int>(ctx->cinfo.image_width),
                ctx->cinfo.out_color_space == JCS_GRAYSCALE ? CV_8UC1 : CV_8UC3);
  // The output size is the image size: no scaling is requested.
  if (!JpegPixels(*ctx, image.data, image.step)) throw InputError(path, "", JpegProblem(*ctx));
  return Orient(image, orientation);
}

// ---- PNG ----

struct PngContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[kMessageSize] = {};
  ~PngContext() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
  }
};

[[noreturn]] void PngError(png_structp png, png_const_charp message) {
  CopyMessage(static_cast<PngContext*>(png_get_error_ptr(png))->message, message);
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}  // see the header

// Reads the header and sets the transforms; false with ctx.message.
bool PngHeader(PngContext& ctx, FILE* file, bool color) {
  png_structp png = ctx.png;
  png_infop info = ctx.info;
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  // Sizes are checked below with avdet's message.
  png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_read_info(png, info);
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  const bool has_trns = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
  if (color) {
    if (depth == 16) png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if ((type & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if ((type & PNG_COLOR_MASK_COLOR) != 0) png_set_bgr(png);
    else png_set_gray_to_rgb(png);
  } else {
    // As OpenCV's IMREAD_UNCHANGED: grey stays one channel; grey with
    // alpha becomes BGRA, palettes BGR, or BGRA with transparency.
    // Transparency of a grey image is dropped, as OpenCV drops it.
    const bool trns = has_trns && (type & PNG_COLOR_MASK_COLOR) != 0;
    const bool alpha = (type & PNG_COLOR_MASK_ALPHA) != 0 || trns;
    if (depth == 16) png_set_swap(png);  // host order (little-endian hosts)
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if ((type & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (trns) png_set_tRNS_to_alpha(png);
    if (type == PNG_COLOR_TYPE_GRAY_ALPHA || ((type & PNG_COLOR_MASK_COLOR) == 0 && alpha)) png_set_gray_to_rgb(png);
    if ((type & PNG_COLOR_MASK_COLOR) != 0 || alpha) png_set_bgr(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool PngPixels(PngContext& ctx, png_bytepp rows) {
  if (setjmp(png_jmpbuf(ctx.png))) return false;
  png_read_image(ctx.png, rows);
  return true;
}

cv::Mat DecodePng(const std::string& path, FILE* file, ImageDecodeMode mode, int64_t max_pixels) {
  PngContext ctx;
  ctx.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, PngError, PngWarning);
  if (ctx.png != nullptr) ctx.info = png_create_info_struct(ctx.png);
  if (ctx.png == nullptr || ctx.info == nullptr) throw InputError(path, "", "libpng cannot start (out of memory)");
  if (!PngHeader(ctx, file, mode == ImageDecodeMode::kColor)) {
    throw InputError(path, "", std::string("corrupt PNG (libpng: ") + ctx.message + ")");
  }
  const png_uint_32 width = png_get_image_width(ctx.png, ctx.info);
  const png_uint_32 height = png_get_image_height(ctx.png, ctx.info);
  CheckPixels(path, width, height, max_pixels);
  const int channels = png_get_channels(ctx.png, ctx.info);
  const int depth = png_get_bit_depth(ctx.png, ctx.info);
  if (channels < 1 || channels > 4 || (depth != 8 && depth != 16) ||
      png_get_rowbytes(ctx.png, ctx.info) != static_cast<size_t>(width) * channels * (depth / 8)) {
    throw InputError(path, "", "unsupported PNG layout: " + std::to_string(channels) + " channels of " +
                                   std::to_string(depth) + " bits");
  }
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, channels));
  std::vector<png_bytep> rows(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = image.ptr<png_byte>(static_cast<int>(y));
  if (!PngPixels(ctx, rows.data())) {
    throw InputError(path, "", std::string("corrupt PNG (libpng: ") + ctx.message + ")");
  }
  return image;
}

// ---- BMP and TIFF ----

bool IsBmpOrTiff(const unsigned char* head, size_t got) {
  if (got >= 2 && head[0] == 'B' && head[1] == 'M') return true;
  if (got >= 4 && head[0] == 'I' && head[1] == 'I' && head[2] == 42 && head[3] == 0) return true;
  return got >= 4 && head[0] == 'M' && head[1] == 'M' && head[2] == 0 && head[3] == 42;
}


cv::Mat Fallback(const std::string& path, ImageDecodeMode mode) {
  std::vector<uchar> bytes;
  {
    std::ifstream in = OpenInputFile(path, "an image", /*binary=*/true);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, mode == ImageDecodeMode::kColor ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path, "", "cannot decode the image: " + e.err);
  }
  if (image.empty()) throw InputError(path, "", "cannot decode the image");
  return image;
}

}  // namespace

cv::Mat DecodeImage(const std::string& path, ImageDecodeMode mode, int64_t max_pixels) {
  unsigned char head[8] = {};
  size_t got = 0;
  {
    File file(path);
    got = std::fread(head, 1, sizeof head, file.get());
    if (got == 0) throw InputError(path, "", "empty file; expected an image");
    std::rewind(file.get());
    if (got >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF) {
      return DecodeJpeg(path, file.get(), mode, max_pixels);
    }
    if (got == 8 && std::memcmp(head, kPngSignature, 8) == 0) return DecodePng(path, file.get(), mode, max_pixels);
  }
  // A .jpg or .png that is neither: ReadImageSize's message says what it starts with.
  if (IsSupportedImageExtension(std::filesystem::path(path).extension().string())) ReadImageSize(path);
  if (!IsBmpOrTiff(head, got)) {
    throw InputError(path, "", "not a JPEG, PNG, BMP or TIFF image (it starts with " + HexBytes(head, std::min<size_t>(got, 4)) + ")");
  }
  cv::Mat image = Fallback(path, mode);
  CheckPixels(path, static_cast<unsigned long>(image.cols), static_cast<unsigned long>(image.rows), max_pixels);
  return image;
}

}  // namespace avdet
