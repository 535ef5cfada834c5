// The width and height of an image, read from its header without decoding
// the pixels.
//
// Supported: JPEG (.jpg, .jpeg) and PNG (.png), extensions compared
// case-insensitively; any other extension is an InputError that lists
// these. The decoder is chosen by the file's first bytes, not by the
// extension, as PIL (and so Ultralytics) opens images: a PNG saved as
// "x.jpg" is read as a PNG. A file that starts with neither signature is
// an error.
//   JPEG: libjpeg's jpeg_read_header (markers up to the first scan). The
//         EXIF orientation (IFD0 tag 274, the first APP1 segment that starts
//         with "Exif\0\0", read with libexif) is honoured: orientations 5,
//         6, 7 and 8 (a transposition or a quarter turn) swap width and
//         height, which is the size OpenCV's imread gives the pixels that
//         Ultralytics scales labels by. (Ultralytics' exif_size, used for
//         its label cache only, swaps for 6 and 8 alone.) An EXIF block
//         libexif cannot read, or an orientation outside 1..8, counts as 1,
//         as PIL's failures do in exif_size.
//   PNG:  libpng's png_read_info (chunks up to the first IDAT); no
//         orientation (Ultralytics applies EXIF to JPEG only).
// Errors are InputErrors naming the file and what the decoder reported
// ("Not a JPEG file: ...", "IHDR: CRC error", "truncated before the image
// header"); the libraries print nothing. A header that runs on past
// kMaxImageHeaderBytes (markers or chunks without end), and a width or a
// height of 0 or above kMaxImageSide (core/dataset.h), are errors too.
// A regular file is read with open/fstat/read, through a buffer; anything
// else goes through OpenInputFile (io/input_file.h), which refuses
// directories and other non-regular files with its message.
#pragma once

#include <string>

namespace avdet {

// The most bytes read from an image before its size is known.
inline constexpr long long kMaxImageHeaderBytes = 16LL << 20;

struct ImageSize {
  int width = 0;   // pixels, after the EXIF orientation
  int height = 0;  // pixels, after the EXIF orientation

  friend bool operator==(const ImageSize&, const ImageSize&) = default;
};

// True for the extensions ReadImageSize reads (".jpg", ".JPEG", ".png", ...);
// `extension` includes the dot.
bool IsSupportedImageExtension(const std::string& extension);

// The size of the image at `path`; throws InputError (see above).
ImageSize ReadImageSize(const std::string& path);

// `size` bytes as "0x89 0x50 ...", for messages that say what a file starts with.
std::string HexBytes(const unsigned char* data, size_t size);

// The EXIF orientation (IFD0 tag 274, 1..8) of an APP1 payload that starts
// with "Exif\0\0", read with libexif; 1 when the tag is absent, the block
// unreadable or the value outside 1..8.
int ExifOrientation(const unsigned char* data, unsigned int size);

}  // namespace avdet
