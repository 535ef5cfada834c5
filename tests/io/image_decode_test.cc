// DecodeImage (io/image_decode.h): the pixels OpenCV's imread gives for
// every valid JPEG and PNG kind, nothing on stderr, and one InputError for
// each corruption libjpeg and libpng would otherwise only print.
#include "avdet/io/image_decode.h"

#include <gtest/gtest.h>
#include <png.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet {
namespace {

constexpr int64_t kLimit = 64000000;

std::string Sample(const std::string& name) {
  return testing::DataPath("multiclass/mc_09_mixed_sizes/yolo/images/test/" + name);
}

std::string ReadBytes(const std::string& path) { return testing::ReadFileBytes(path); }

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Decodes with stderr captured; fails the test if anything was printed.
cv::Mat DecodeQuietly(const std::string& path, ImageDecodeMode mode, int64_t limit = kLimit) {
  ::testing::internal::CaptureStderr();
  cv::Mat image;
  try {
    image = DecodeImage(path, mode, limit);
  } catch (...) {
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << path;
    throw;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << path;
  return image;
}

// The InputError's message, after checking it names the file and that
// nothing reached stderr.
std::string ErrorOf(const std::string& path, ImageDecodeMode mode = ImageDecodeMode::kColor, int64_t limit = kLimit) {
  try {
    DecodeQuietly(path, mode, limit);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << path << " decoded without an error";
  return "";
}

// A PNG written with libpng: every sample kind OpenCV's writer cannot make.
struct PngSpec {
  const char* name;
  int color_type;
  int bit_depth;
  bool trns = false;
  bool interlaced = false;
};

std::string WritePng(const testing::ScratchDir& dir, const PngSpec& spec, int width = 37, int height = 23) {
  const std::string path = (dir.path() / (std::string(spec.name) + ".png")).string();
  FILE* file = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, spec.bit_depth, spec.color_type,
               spec.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (spec.color_type == PNG_COLOR_TYPE_PALETTE) {
    png_color palette[16];
    png_byte alpha[16];
    for (int i = 0; i < 16; ++i) {
      palette[i] = {static_cast<png_byte>(i * 16), static_cast<png_byte>(255 - i * 9), static_cast<png_byte>(i * 5)};
      alpha[i] = static_cast<png_byte>(i * 17);
    }
    png_set_PLTE(png, info, palette, 16);
    if (spec.trns) png_set_tRNS(png, info, alpha, 16, nullptr);
  } else if (spec.trns) {
    png_color_16 value{};
    value.gray = 3;
    value.red = 3;
    value.green = 5;
    value.blue = 7;
    png_set_tRNS(png, info, nullptr, 0, &value);
  }
  png_write_info(png, info);
  const int channels = png_get_channels(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  std::vector<std::vector<png_byte>> rows(height, std::vector<png_byte>(row_bytes));
  uint32_t state = 12345;
  for (auto& row : rows) {
    for (auto& byte : row) {
      state = state * 1664525u + 1013904223u;
      byte = static_cast<png_byte>(state >> 24);
    }
    if (spec.color_type == PNG_COLOR_TYPE_PALETTE && spec.bit_depth == 8) {
      for (auto& byte : row) byte &= 15;  // indices inside the palette
    }
  }
  (void)channels;
  std::vector<png_bytep> pointers;
  for (auto& row : rows) pointers.push_back(row.data());
  png_write_image(png, pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
  return path;
}

TEST(DecodeImageTest, SamplesAsImreadGivesThem) {
  for (const auto& entry : std::filesystem::directory_iterator(Sample(""))) {
    const std::string path = entry.path().string();
    EXPECT_TRUE(Same(DecodeQuietly(path, ImageDecodeMode::kColor), cv::imread(path, cv::IMREAD_COLOR))) << path;
    EXPECT_TRUE(Same(DecodeQuietly(path, ImageDecodeMode::kUnchanged), cv::imread(path, cv::IMREAD_UNCHANGED)))
        << path;
  }
}

TEST(DecodeImageTest, EveryPngKindAsImreadGivesIt) {
  testing::ScratchDir dir;
  const PngSpec specs[] = {
      {"grey1", PNG_COLOR_TYPE_GRAY, 1},
      {"grey2", PNG_COLOR_TYPE_GRAY, 2},
      {"grey8", PNG_COLOR_TYPE_GRAY, 8},
      {"grey16", PNG_COLOR_TYPE_GRAY, 16},
      {"grey8_trns", PNG_COLOR_TYPE_GRAY, 8, true},
      {"grey_alpha8", PNG_COLOR_TYPE_GRAY_ALPHA, 8},
      {"grey_alpha16", PNG_COLOR_TYPE_GRAY_ALPHA, 16},
      {"rgb8", PNG_COLOR_TYPE_RGB, 8},
      {"rgb16", PNG_COLOR_TYPE_RGB, 16},
      {"rgb8_trns", PNG_COLOR_TYPE_RGB, 8, true},
      {"rgba8", PNG_COLOR_TYPE_RGB_ALPHA, 8},
      {"rgba16", PNG_COLOR_TYPE_RGB_ALPHA, 16},
      {"palette4", PNG_COLOR_TYPE_PALETTE, 4},
      {"palette8_trns", PNG_COLOR_TYPE_PALETTE, 8, true},
      {"rgb8_adam7", PNG_COLOR_TYPE_RGB, 8, false, true},
      {"grey16_adam7", PNG_COLOR_TYPE_GRAY, 16, false, true},
  };
  for (const PngSpec& spec : specs) {
    const std::string path = WritePng(dir, spec);
    EXPECT_TRUE(Same(DecodeQuietly(path, ImageDecodeMode::kColor), cv::imread(path, cv::IMREAD_COLOR))) << spec.name;
    const cv::Mat unchanged = DecodeQuietly(path, ImageDecodeMode::kUnchanged);
    const cv::Mat reference = cv::imread(path, cv::IMREAD_UNCHANGED);
    EXPECT_TRUE(Same(unchanged, reference))
        << spec.name << ": " << unchanged.channels() << " channels depth " << unchanged.depth() << ", imread "
        << reference.channels() << " channels depth " << reference.depth();
  }
}

TEST(DecodeImageTest, JpegKindsAndExifOrientationAsImreadGivesThem) {
  testing::ScratchDir dir;
  cv::Mat image(45, 70, CV_8UC3);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(7, 7), 2);
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
  const std::string baseline(bytes.begin(), bytes.end());
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_PROGRESSIVE, 1});
  const std::string progressive(bytes.begin(), bytes.end());
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::imencode(".jpg", grey, bytes);
  const std::string grey_jpeg(bytes.begin(), bytes.end());
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_RST_INTERVAL, 2, cv::IMWRITE_JPEG_OPTIMIZE, 1});
  const std::string full_chroma(bytes.begin(), bytes.end());
  std::vector<std::string> paths = {dir.Write("baseline.jpg", baseline), dir.Write("progressive.jpg", progressive),
                                    dir.Write("grey.jpg", grey_jpeg), dir.Write("restarts.jpg", full_chroma)};
  // EXIF orientation 1..8 in a little-endian IFD0 right after SOI.
  for (int orientation = 1; orientation <= 8; ++orientation) {
    std::string tiff = std::string("II*\0\x08\0\0\0\x01\0\x12\x01\x03\0\x01\0\0\0", 18);
    tiff += static_cast<char>(orientation);
    tiff += std::string("\0\0\0\0\0\0\0", 7);
    const std::string payload = std::string("Exif\0\0", 6) + tiff;
    const size_t length = payload.size() + 2;
    const std::string segment =
        std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) + static_cast<char>(length & 0xff) + payload;
    paths.push_back(dir.Write("exif" + std::to_string(orientation) + ".jpg",
                              baseline.substr(0, 2) + segment + baseline.substr(2)));
  }
  for (const std::string& path : paths) {
    const cv::Mat color = DecodeQuietly(path, ImageDecodeMode::kColor);
    EXPECT_TRUE(Same(color, cv::imread(path, cv::IMREAD_COLOR))) << path << " " << color.size();
    EXPECT_TRUE(Same(DecodeQuietly(path, ImageDecodeMode::kUnchanged), cv::imread(path, cv::IMREAD_UNCHANGED)))
        << path;
  }
  // A PNG under a .jpg name is decoded as the PNG it is.
  const std::string png_named_jpg = dir.Write("png.jpg", ReadBytes(Sample("dash_000.png")));
  EXPECT_TRUE(Same(DecodeQuietly(png_named_jpg, ImageDecodeMode::kColor), cv::imread(Sample("dash_000.png"))));
}

// The offset just past the start-of-scan segment of the last scan.
size_t ScanData(const std::string& jpeg) {
  const size_t sos = jpeg.rfind("\xFF\xDA");
  return sos + 2 + ((static_cast<unsigned char>(jpeg[sos + 2]) << 8) | static_cast<unsigned char>(jpeg[sos + 3]));
}

TEST(DecodeImageTest, CorruptJpegsAreOneErrorEach) {
  testing::ScratchDir dir;
  const std::string jpeg = ReadBytes(Sample("dash_013.jpg"));
  const size_t data = ScanData(jpeg);
  const size_t middle = data + (jpeg.size() - data) / 2;
  // Cut anywhere after the header: libjpeg would fill the rest with grey.
  for (const size_t cut : {data + 10, middle, jpeg.size() - 2}) {
    const std::string path = dir.Write("cut" + std::to_string(cut) + ".jpg", jpeg.substr(0, cut));
    EXPECT_NE(ErrorOf(path).find("the JPEG is truncated (libjpeg: Premature end of JPEG file)"), std::string::npos);
  }
  // Cut inside the header.
  EXPECT_NE(ErrorOf(dir.Write("head.jpg", jpeg.substr(0, 300))).find("truncated"), std::string::npos);
  // A marker inside the entropy-coded data: the rest of the segment is lost.
  const std::string marker = jpeg.substr(0, middle) + "\xFF\xD3" + jpeg.substr(middle);
  EXPECT_NE(ErrorOf(dir.Write("marker.jpg", marker)).find("corrupt JPEG (libjpeg: Corrupt JPEG data"),
            std::string::npos);
  // Extraneous bytes before EOI leave every pixel: decoded, silently.
  const std::string extra = jpeg.substr(0, jpeg.size() - 2) + std::string("\0\0\0", 3) + "\xFF\xD9";
  EXPECT_TRUE(Same(DecodeQuietly(dir.Write("extra.jpg", extra), ImageDecodeMode::kColor),
                   cv::imread(Sample("dash_013.jpg"))));
  // Not a JPEG at all, though named one.
  EXPECT_NE(ErrorOf(dir.Write("text.jpg", "hello, world")).find("neither a JPEG nor a PNG"), std::string::npos);
  EXPECT_NE(ErrorOf(dir.Write("empty.jpg", "")).find("empty file"), std::string::npos);
}

// Replaces the CRC of the first chunk of `type` with a wrong one.
std::string BreakCrc(std::string png, const std::string& type) {
  const size_t at = png.find(type);
  const size_t length = (static_cast<unsigned char>(png[at - 4]) << 24) | (static_cast<unsigned char>(png[at - 3]) << 16) |
                        (static_cast<unsigned char>(png[at - 2]) << 8) | static_cast<unsigned char>(png[at - 1]);
  png[at + 4 + length] ^= 0x55;
  return png;
}

TEST(DecodeImageTest, CorruptPngsAreOneErrorEachAndAncillaryDamageIsSkipped) {
  testing::ScratchDir dir;
  const std::string png = ReadBytes(Sample("dash_000.png"));
  EXPECT_NE(ErrorOf(dir.Write("idat_crc.png", BreakCrc(png, "IDAT"))).find("corrupt PNG (libpng: IDAT: CRC error)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir.Write("ihdr_crc.png", BreakCrc(png, "IHDR"))).find("IHDR: CRC error"), std::string::npos);
  EXPECT_NE(ErrorOf(dir.Write("cut.png", png.substr(0, png.size() / 2))).find("corrupt PNG (libpng:"),
            std::string::npos);
  // A text chunk with a broken CRC is skipped with a libpng warning: the
  // pixels are whole, so the image decodes, and nothing is printed.
  const std::string text("\0\0\0\x05tEXtab\0cd\0\0\0\0", 17);
  const size_t idat = png.find("IDAT") - 4;
  const std::string with_text = png.substr(0, idat) + text + png.substr(idat);
  EXPECT_TRUE(Same(DecodeQuietly(dir.Write("text_crc.png", with_text), ImageDecodeMode::kColor),
                   cv::imread(Sample("dash_000.png"))));
}

TEST(DecodeImageTest, SizeIsCheckedBeforeDecoding) {
  // 640 x 480 = 307200 pixels.
  const std::string message = ErrorOf(Sample("dash_000.png"), ImageDecodeMode::kColor, 300000);
  EXPECT_NE(message.find("is 640 x 480 pixels; images may have at most 300000 pixels"), std::string::npos) << message;
  const std::string jpeg_message = ErrorOf(Sample("dash_001.jpg"), ImageDecodeMode::kColor, 50000);
  EXPECT_NE(jpeg_message.find("is 320 x 240 pixels; images may have at most 50000 pixels"), std::string::npos)
      << jpeg_message;
  EXPECT_NO_THROW(DecodeQuietly(Sample("dash_000.png"), ImageDecodeMode::kColor, 307200));
}

// Only JPEG, PNG, BMP and TIFF reach a decoder: a file that looks like
// DICOM to OpenCV (GDCM aborted the process on this one, a fuzzer's find)
// is refused by its first bytes; BMP and TIFF still decode.
TEST(DecodeImageTest, OnlyTheFourFrameFormatsReachADecoder) {
  testing::ScratchDir dir;
  std::string dicom(128, '\0');
  dicom += "DICM";
  dicom += std::string("\x02\0\x10\0UI\x14\0", 8);
  const std::string fake = dir.Write("frame", dicom);
  const std::string m = ErrorOf(fake);
  EXPECT_NE(m.find("not a JPEG, PNG, BMP or TIFF image (it starts with 0x00 0x00 0x00 0x00)"), std::string::npos) << m;
  const std::string png_like = dir.Write("frame2", std::string("\x89PNN10__cxxabiv1") + std::string(110, '\0') + "DICM");
  EXPECT_NE(ErrorOf(png_like).find("it starts with 0x89 0x50 0x4e 0x4e)"), std::string::npos);
  const cv::Mat grey(6, 5, CV_8UC1, cv::Scalar(77));
  for (const char* name : {"a.bmp", "a.tiff"}) {
    const std::string path = (dir.path() / name).string();
    ASSERT_TRUE(cv::imwrite(path, grey));
    const cv::Mat back = DecodeImage(path, ImageDecodeMode::kUnchanged, kLimit);
    EXPECT_EQ(back.size(), grey.size()) << name;
    EXPECT_EQ(back.at<uchar>(2, 3), 77) << name;
  }
}

TEST(DecodeImageTest, WhatIsNotAFileIsRefused) {
  testing::ScratchDir dir;
  EXPECT_THROW(DecodeImage(dir.path().string(), ImageDecodeMode::kColor, kLimit), InputError);
  EXPECT_THROW(DecodeImage((dir.path() / "missing.png").string(), ImageDecodeMode::kColor, kLimit), InputError);
}

}  // namespace
}  // namespace avdet
