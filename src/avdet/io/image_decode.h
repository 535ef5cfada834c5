// Decoding JPEG and PNG images into OpenCV matrices, with every complaint of
// the decoders turned into one InputError instead of lines on stderr.
//
// OpenCV's imread and imdecode leave libjpeg's and libpng's default message
// handlers in place: a corrupt JPEG is decoded with grey blocks where its
// data was lost and only libjpeg's own line on stderr says so ("Corrupt JPEG
// data: premature end of data segment"), and libpng prints "libpng warning:"
// and "libpng error:" lines. DecodeImage decodes through the same libraries
// with handlers of its own:
//
//   JPEG (libjpeg-turbo, streamed from the file): libjpeg's warnings that
//     mean pixels were lost or invented are errors: a premature end of the
//     file (JWRN_JPEG_EOF, "the JPEG is truncated"), a premature end of a
//     data segment, a marker where restart data was expected, a bad Huffman
//     or arithmetic code, an invalid progression or sequential scan. The
//     warnings that leave every pixel as written are ignored: extraneous
//     bytes before a marker (cameras often write them before EOI), an
//     unknown JFIF revision or Adobe transform, a corrupt ICC profile.
//     Output as OpenCV's IMREAD_COLOR gives it: 8-bit BGR (JCS_EXT_BGR),
//     greyscale expanded, the EXIF orientation applied (read with libexif,
//     as image_size.h does). CMYK and YCCK JPEGs go through cv::imdecode.
//   PNG (libpng, streamed): errors (CRC errors in critical chunks, a
//     truncated IDAT, bad filters) are InputErrors with libpng's message;
//     warnings (an incorrect sRGB profile, a CRC error in an ancillary
//     chunk, which libpng skips) are ignored. kColor: 8-bit BGR as
//     IMREAD_COLOR (16-bit samples keep their high byte, palettes and grey
//     expanded, alpha dropped); kUnchanged: the samples as stored (1 to 4
//     channels, 8 or 16 bits, BGR(A) order), as IMREAD_UNCHANGED.
//   BMP and TIFF (by their signatures, "BM", "II*\0", "MM\0*"):
//     cv::imdecode, a cv::Exception or an empty result becoming an
//     InputError; the size is checked after decoding (OpenCV's own limit,
//     OPENCV_IO_MAX_IMAGE_PIXELS, 2^30 by default, bounds the allocation).
//   Anything else is an InputError naming its first bytes: OpenCV's other
//     decoders (DICOM through GDCM, which aborts the process on some
//     malformed files, EXR, HDR, ...) are never reached, as no camera frame
//     is in those formats.
//
// JPEG and PNG sizes are checked against `max_pixels` from the header,
// before the pixels are allocated. A file that does not start with the signature of its type
// is read by the type its first bytes give (a PNG named .jpg is a PNG).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace avdet {

enum class ImageDecodeMode {
  kColor,      // 8-bit, 3 channels, BGR (cv::IMREAD_COLOR)
  kUnchanged,  // as stored (cv::IMREAD_UNCHANGED)
};

// Decodes the image at `path`; throws InputError naming the file and what
// the decoder reported, or that the image has more than `max_pixels` pixels.
cv::Mat DecodeImage(const std::string& path, ImageDecodeMode mode, int64_t max_pixels);

}  // namespace avdet
