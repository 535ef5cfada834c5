#include "avdet/io/image_size.h"

// clang-format off
#include <cstddef>
#include <cstdio>  // jpeglib.h needs FILE and size_t first
#include <jpeglib.h>
// clang-format on
#include <libexif/exif-data.h>
#include <png.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstring>
#include <fstream>
#include <optional>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/io/input_file.h"

// libjpeg and libpng report errors through callbacks that must not return.
// They leave by longjmp back to the function that called into the library
// (ReadJpegHeader, ReadPngHeader), which then returns false; the InputError
// is thrown in C++ code only, never through the libraries' C frames. The
// functions that call setjmp hold only trivially destructible locals, and
// the callbacks that may jump hold none when they do.

namespace avdet {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr size_t kMessageSize = 256;

// The bytes of a file through a buffer of its own, counted against
// kMaxImageHeaderBytes. A regular file is read with open/fstat/read (the
// fewest system calls: the image of every label file is opened);
// anything else goes through OpenInputFile, which refuses directories and
// other non-regular files with its message, and pipes are read as streams.
class ByteSource {
 public:
  explicit ByteSource(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    struct stat st {};
    if (fd_ >= 0 && (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode))) {
      ::close(fd_);
      fd_ = -1;
    }
    if (fd_ < 0) in_.emplace(OpenInputFile(path, "an image (JPEG or PNG)", /*binary=*/true));
    // The first bytes, which choose the decoder.
    while (len_ < kHeadSize) {
      const size_t got = ReadRaw(buffer_ + len_, sizeof buffer_ - len_);
      if (got == 0) break;
      len_ += got;
    }
  }
  ~ByteSource() {
    if (fd_ >= 0) ::close(fd_);
  }
  ByteSource(const ByteSource&) = delete;
  ByteSource& operator=(const ByteSource&) = delete;

  static constexpr size_t kHeadSize = 8;
  const unsigned char* head() const { return buffer_; }
  size_t head_size() const { return std::min(len_, kHeadSize); }

  // Up to n bytes; fewer only at the end of the file or on a read error.
  size_t Read(void* dst, size_t n) noexcept {
    auto* out = static_cast<unsigned char*>(dst);
    size_t got = 0;
    while (got < n) {
      if (pos_ == len_) {
        pos_ = len_ = 0;
        if (n - got >= sizeof buffer_) {  // large: straight into dst
          const size_t direct = ReadRaw(out + got, n - got);
          if (direct == 0) break;
          got += direct;
          continue;
        }
        len_ = ReadRaw(buffer_, sizeof buffer_);
        if (len_ == 0) break;
      }
      const size_t take = std::min(n - got, len_ - pos_);
      std::memcpy(out + got, buffer_ + pos_, take);
      pos_ += take;
      got += take;
    }
    consumed_ += static_cast<long long>(got);
    return got;
  }
  bool TooLong() const { return consumed_ > kMaxImageHeaderBytes; }

 private:
  size_t ReadRaw(unsigned char* dst, size_t n) noexcept {
    if (fd_ >= 0) {
      for (;;) {
        const ssize_t got = ::read(fd_, dst, n);
        if (got >= 0) return static_cast<size_t>(got);
        if (errno != EINTR) return 0;
      }
    }
    in_->read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(n));
    return static_cast<size_t>(in_->gcount());
  }

  int fd_ = -1;
  std::optional<std::ifstream> in_;
  unsigned char buffer_[8192];
  size_t pos_ = 0, len_ = 0;
  long long consumed_ = 0;
};

const char kTruncated[] = "truncated before the end of the image header";
const char kTooLong[] = "the header runs past 16 MiB without reaching the image data";

void CopyMessage(char* dst, const char* src) {
  std::strncpy(dst, src, kMessageSize - 1);
  dst[kMessageSize - 1] = '\0';
}

// ---- JPEG ----

struct JpegContext {
  // Here rather than in ReadJpegHeader: a local changed after setjmp would
  // be indeterminate after the longjmp.
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr error;
  jpeg_source_mgr source;
  std::jmp_buf jump;
  ByteSource* bytes = nullptr;
  char message[std::max<size_t>(kMessageSize, JMSG_LENGTH_MAX)] = {};
  JOCTET buffer[4096];
};

JpegContext* ContextOf(j_common_ptr cinfo) { return static_cast<JpegContext*>(cinfo->client_data); }

[[noreturn]] void JpegFail(j_common_ptr cinfo, const char* message) {
  JpegContext* ctx = ContextOf(cinfo);
  CopyMessage(ctx->message, message);
  std::longjmp(ctx->jump, 1);
}

[[noreturn]] void JpegErrorExit(j_common_ptr cinfo) {
  JpegContext* ctx = ContextOf(cinfo);
  (*cinfo->err->format_message)(cinfo, ctx->message);
  std::longjmp(ctx->jump, 1);
}
void JpegEmitMessage(j_common_ptr, int) {}  // warnings and traces: silent
void JpegOutputMessage(j_common_ptr) {}

void JpegInitSource(j_decompress_ptr) {}
void JpegTermSource(j_decompress_ptr) {}

boolean JpegFillInputBuffer(j_decompress_ptr cinfo) {
  JpegContext* ctx = ContextOf(reinterpret_cast<j_common_ptr>(cinfo));
  const size_t got = ctx->bytes->Read(ctx->buffer, sizeof ctx->buffer);
  if (got == 0) JpegFail(reinterpret_cast<j_common_ptr>(cinfo), kTruncated);
  if (ctx->bytes->TooLong()) JpegFail(reinterpret_cast<j_common_ptr>(cinfo), kTooLong);
  ctx->source.next_input_byte = ctx->buffer;
  ctx->source.bytes_in_buffer = got;
  return TRUE;
}

void JpegSkipInputData(j_decompress_ptr cinfo, long num_bytes) {
  if (num_bytes <= 0) return;
  jpeg_source_mgr* src = cinfo->src;
  auto remaining = static_cast<size_t>(num_bytes);
  while (remaining > src->bytes_in_buffer) {
    remaining -= src->bytes_in_buffer;
    src->bytes_in_buffer = 0;
    JpegFillInputBuffer(cinfo);
  }
  src->next_input_byte += remaining;
  src->bytes_in_buffer -= remaining;
}

}  // namespace

int ExifOrientation(const unsigned char* data, unsigned int size) {
  ExifData* exif = exif_data_new();
  if (exif == nullptr) return 1;
  // Load as written: no entries added or dropped to follow the standard.
  exif_data_unset_option(exif, EXIF_DATA_OPTION_FOLLOW_SPECIFICATION);
  exif_data_load_data(exif, data, size);
  int orientation = 1;
  if (ExifEntry* entry = exif_content_get_entry(exif->ifd[EXIF_IFD_0], EXIF_TAG_ORIENTATION);
      entry != nullptr && entry->data != nullptr && entry->components >= 1) {
    const ExifByteOrder order = exif_data_get_byte_order(exif);
    if (entry->format == EXIF_FORMAT_SHORT && entry->size >= 2) {
      orientation = exif_get_short(entry->data, order);
    } else if (entry->format == EXIF_FORMAT_LONG && entry->size >= 4) {
      orientation = static_cast<int>(std::min<ExifLong>(exif_get_long(entry->data, order), 1000));
    }
  }
  exif_data_unref(exif);
  return orientation >= 1 && orientation <= 8 ? orientation : 1;
}

namespace {

// Fills width, height and orientation; false with ctx.message on failure.
bool ReadJpegHeader(JpegContext& ctx, unsigned long* width, unsigned long* height, int* orientation) {
  ctx.cinfo = {};
  jpeg_decompress_struct& cinfo = ctx.cinfo;
  cinfo.err = jpeg_std_error(&ctx.error);
  ctx.error.error_exit = JpegErrorExit;
  ctx.error.emit_message = JpegEmitMessage;
  ctx.error.output_message = JpegOutputMessage;
  cinfo.client_data = &ctx;
  if (setjmp(ctx.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  ctx.source.next_input_byte = nullptr;
  ctx.source.bytes_in_buffer = 0;
  ctx.source.init_source = JpegInitSource;
  ctx.source.fill_input_buffer = JpegFillInputBuffer;
  ctx.source.skip_input_data = JpegSkipInputData;
  ctx.source.resync_to_restart = jpeg_resync_to_restart;
  ctx.source.term_source = JpegTermSource;
  cinfo.src = &ctx.source;
  jpeg_save_markers(&cinfo, JPEG_APP0 + 1, 0xFFFF);
  jpeg_read_header(&cinfo, TRUE);
  *width = cinfo.image_width;
  *height = cinfo.image_height;
  *orientation = 1;
  // PIL reads the first APP1 segment that starts with "Exif\0\0".
  for (jpeg_saved_marker_ptr m = cinfo.marker_list; m != nullptr; m = m->next) {
    if (m->marker == JPEG_APP0 + 1 && m->data_length >= 6 && std::memcmp(m->data, "Exif\0\0", 6) == 0) {
      *orientation = ExifOrientation(m->data, m->data_length);
      break;
    }
  }
  jpeg_destroy_decompress(&cinfo);
  return true;
}

// ---- PNG ----

struct PngContext {
  ByteSource* bytes = nullptr;
  char message[kMessageSize] = {};
};

[[noreturn]] void PngError(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  CopyMessage(ctx->message, message);
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}  // silent

void PngRead(png_structp png, png_bytep data, size_t length) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (ctx->bytes->Read(data, length) < length) png_error(png, kTruncated);
  if (ctx->bytes->TooLong()) png_error(png, kTooLong);
}

bool ReadPngHeader(PngContext& ctx, unsigned long* width, unsigned long* height) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, PngError, PngWarning);
  if (png == nullptr) {
    CopyMessage(ctx.message, "libpng cannot start (out of memory)");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    CopyMessage(ctx.message, "libpng cannot start (out of memory)");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &ctx, PngRead);
  // Sizes are checked against kMaxImageSide below, with avdet's message.
  png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_read_info(png, info);
  *width = png_get_image_width(png, info);
  *height = png_get_image_height(png, info);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

std::string LowerExtension(const std::string& path) {
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) ||
      dot == (slash == std::string::npos ? 0 : slash + 1)) {
    return "";
  }
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return ext;
}


}  // namespace

std::string HexBytes(const unsigned char* data, size_t size) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < size; ++i) {
    if (i) out += ' ';
    out += "0x";
    out += kHex[data[i] >> 4];
    out += kHex[data[i] & 15];
  }
  return out;
}

bool IsSupportedImageExtension(const std::string& extension) {
  const std::string ext = LowerExtension("x" + extension);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

ImageSize ReadImageSize(const std::string& path) {
  if (!IsSupportedImageExtension(LowerExtension(path))) {
    throw InputError(path, "", "unsupported image type; expected .jpg, .jpeg or .png (any case)");
  }
  ByteSource bytes(path);
  unsigned long width = 0, height = 0;
  int orientation = 1;
  const unsigned char* head = bytes.head();
  if (bytes.head_size() >= 2 && head[0] == 0xFF && head[1] == 0xD8) {
    JpegContext ctx;
    ctx.bytes = &bytes;
    if (!ReadJpegHeader(ctx, &width, &height, &orientation)) {
      throw InputError(path, "", std::string("unreadable JPEG header: ") + ctx.message);
    }
  } else if (bytes.head_size() == 8 && std::memcmp(head, kPngSignature, 8) == 0) {
    PngContext ctx;
    ctx.bytes = &bytes;
    if (!ReadPngHeader(ctx, &width, &height)) {
      throw InputError(path, "", std::string("unreadable PNG header: ") + ctx.message);
    }
  } else if (bytes.head_size() == 0) {
    throw InputError(path, "", "empty file; expected a JPEG or PNG image");
  } else {
    throw InputError(path, "byte 0", "neither a JPEG nor a PNG image: starts with " +
                                         HexBytes(head, bytes.head_size()));
  }
  for (const auto& [name, value] : {std::pair{"width", width}, std::pair{"height", height}}) {
    if (value == 0 || value > static_cast<unsigned long>(kMaxImageSide)) {
      throw InputError(path, "", std::string("image ") + name + " " + std::to_string(value) +
                                     " outside 1.." + std::to_string(kMaxImageSide) + " pixels");
    }
  }
  ImageSize size{static_cast<int>(width), static_cast<int>(height)};
  if (orientation >= 5) std::swap(size.width, size.height);
  return size;
}

}  // namespace avdet
