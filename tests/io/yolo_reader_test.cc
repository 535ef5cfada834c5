// YOLO labels in the Ultralytics layout, names files, prediction files and
// image sizes from headers: normalised boxes to pixels on the image's own
// size, the images/ beside labels/ pairing, every kind of bad line (each
// error naming the file and the line), data.yaml and classes.txt, EXIF
// orientation, and the conformance cases' boxes against their COCO form.
#include "avdet/io/yolo_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/image_size.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::DataPath;
using testing::ScratchDir;

// Sample images of the conformance case mc_09 (sizes from `file`).
std::string SampleImage(const std::string& name) {
  return DataPath("multiclass/mc_09_mixed_sizes/yolo/images/test/" + name);
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `read`, expecting an InputError whose file is `file` and position
// `where`, and whose message names both and holds every `expected` text.
void ExpectYoloError(const std::function<void()>& read, const std::string& file, const std::string& where,
                      const std::vector<std::string>& expected) {
  try {
    read();
    ADD_FAILURE() << "no InputError thrown; expected one for " << file << " " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.where(), where);
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr(file));
    EXPECT_THAT(what, HasSubstr(where));
    for (const std::string& text : expected) EXPECT_THAT(what, HasSubstr(text));
  }
}

using testing::BoxesOf;

std::vector<std::string> KeysOf(const GroundTruthSet& gt) {
  std::vector<std::string> keys;
  for (const ImageInfo& info : gt.images()) keys.push_back(info.key);
  return keys;
}

// ---- image sizes ----

TEST(ImageSizeTest, PngSizes) {
  EXPECT_EQ(ReadImageSize(SampleImage("dash_000.png")), (ImageSize{640, 480}));    // 8-bit RGB
  EXPECT_EQ(ReadImageSize(SampleImage("dash_002.png")), (ImageSize{416, 416}));    // 1-bit colormap
  EXPECT_EQ(ReadImageSize(SampleImage("dash_014.png")), (ImageSize{1920, 1080}));  // 8-bit RGB
  EXPECT_EQ(ReadImageSize(SampleImage("dash_026.png")), (ImageSize{1280, 720}));
}

TEST(ImageSizeTest, JpegBaselineProgressiveAndGreyscale) {
  EXPECT_EQ(ReadImageSize(SampleImage("dash_001.jpg")), (ImageSize{320, 240}));    // baseline
  EXPECT_EQ(ReadImageSize(SampleImage("dash_013.jpg")), (ImageSize{1280, 720}));   // baseline
  EXPECT_EQ(ReadImageSize(SampleImage("dash_003.jpg")), (ImageSize{320, 240}));    // progressive
  EXPECT_EQ(ReadImageSize(SampleImage("dash_009.jpg")), (ImageSize{1920, 1080}));  // progressive
  EXPECT_EQ(ReadImageSize(SampleImage("dash_005.jpg")), (ImageSize{500, 375}));    // baseline grey
  EXPECT_EQ(ReadImageSize(SampleImage("dash_015.jpg")), (ImageSize{416, 416}));    // progressive grey
  EXPECT_EQ(ReadImageSize(SampleImage("dash_025.jpg")), (ImageSize{1920, 1080}));  // baseline grey
}

TEST(ImageSizeTest, ExtensionsAnyCaseAndContentDecides) {
  ScratchDir dir;
  const std::string jpeg = ReadBytes(SampleImage("dash_013.jpg"));
  const std::string png = ReadBytes(SampleImage("dash_000.png"));
  EXPECT_EQ(ReadImageSize(dir.Write("a.JPG", jpeg)), (ImageSize{1280, 720}));
  EXPECT_EQ(ReadImageSize(dir.Write("b.Jpeg", jpeg)), (ImageSize{1280, 720}));
  EXPECT_EQ(ReadImageSize(dir.Write("c.PNG", png)), (ImageSize{640, 480}));
  // A PNG saved under a JPEG name is read as what it is, as PIL does.
  EXPECT_EQ(ReadImageSize(dir.Write("d.jpg", png)), (ImageSize{640, 480}));
  EXPECT_EQ(ReadImageSize(dir.Write("e.png", jpeg)), (ImageSize{1280, 720}));
  EXPECT_TRUE(IsSupportedImageExtension(".JpG"));
  EXPECT_FALSE(IsSupportedImageExtension(".bmp"));
  EXPECT_FALSE(IsSupportedImageExtension(""));
}

// The APP1 segment of an EXIF block whose IFD0 holds only Orientation.
std::string ExifSegment(int orientation, bool big_endian) {
  std::string tiff;
  const auto put16 = [&](int v) {
    if (big_endian) {
      tiff += static_cast<char>((v >> 8) & 0xff);
      tiff += static_cast<char>(v & 0xff);
    } else {
      tiff += static_cast<char>(v & 0xff);
      tiff += static_cast<char>((v >> 8) & 0xff);
    }
  };
  const auto put32 = [&](uint32_t v) {
    if (big_endian) {
      put16(static_cast<int>(v >> 16));
      put16(static_cast<int>(v & 0xffff));
    } else {
      put16(static_cast<int>(v & 0xffff));
      put16(static_cast<int>(v >> 16));
    }
  };
  tiff += big_endian ? "MM" : "II";
  put16(42);
  put32(8);        // IFD0 offset
  put16(1);        // one entry
  put16(0x0112);   // Orientation
  put16(3);        // SHORT
  put32(1);        // one value
  put16(orientation);
  put16(0);        // value padding
  put32(0);        // no next IFD
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const size_t length = payload.size() + 2;
  return std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) + static_cast<char>(length & 0xff) + payload;
}

// `jpeg` with `segments` inserted right after its SOI marker.
std::string WithSegments(const std::string& jpeg, const std::string& segments) {
  return jpeg.substr(0, 2) + segments + jpeg.substr(2);
}

TEST(ImageSizeTest, ExifOrientationSwapsForTranspositionsAndQuarterTurns) {
  ScratchDir dir;
  const std::string jpeg = ReadBytes(SampleImage("dash_013.jpg"));  // 1280 x 720
  for (int orientation = 1; orientation <= 8; ++orientation) {
    for (const bool big_endian : {false, true}) {
      std::string name = std::to_string(orientation);
      name += big_endian ? "mm.jpg" : "ii.jpg";
      const std::string path = dir.Write(name, WithSegments(jpeg, ExifSegment(orientation, big_endian)));
      const ImageSize expected = orientation >= 5 ? ImageSize{720, 1280} : ImageSize{1280, 720};
      EXPECT_EQ(ReadImageSize(path), expected) << "orientation " << orientation << (big_endian ? " MM" : " II");
    }
  }
}

TEST(ImageSizeTest, ExifFirstExifSegmentCountsAndBadExifIsIgnored) {
  ScratchDir dir;
  const std::string jpeg = ReadBytes(SampleImage("dash_013.jpg"));
  std::string xmp = "http://ns.adobe.com/xap/1.0/";
  xmp += '\0';
  xmp += "<x:xmpmeta/>";
  const std::string xmp_segment = std::string("\xFF\xE1", 2) + static_cast<char>((xmp.size() + 2) >> 8) +
                                  static_cast<char>((xmp.size() + 2) & 0xff) + xmp;
  // XMP first, then EXIF: the EXIF orientation still applies.
  EXPECT_EQ(ReadImageSize(dir.Write("xmp.jpg", WithSegments(jpeg, xmp_segment + ExifSegment(6, false)))),
            (ImageSize{720, 1280}));
  // Two EXIF blocks: the first one counts, as in PIL.
  EXPECT_EQ(ReadImageSize(dir.Write("two.jpg", WithSegments(jpeg, ExifSegment(1, false) + ExifSegment(6, false)))),
            (ImageSize{1280, 720}));
  // An EXIF block that is not TIFF, and an orientation out of range: no turn.
  const std::string junk = std::string("Exif\0\0", 6) + "garbage, not TIFF";
  const std::string junk_segment = std::string("\xFF\xE1", 2) + static_cast<char>(0) +
                                   static_cast<char>(junk.size() + 2) + junk;
  EXPECT_EQ(ReadImageSize(dir.Write("junk.jpg", WithSegments(jpeg, junk_segment))), (ImageSize{1280, 720}));
  EXPECT_EQ(ReadImageSize(dir.Write("o9.jpg", WithSegments(jpeg, ExifSegment(9, false)))), (ImageSize{1280, 720}));
}

uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string Be32(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 8) & 0xff),
          static_cast<char>(v & 0xff)};
}

std::string PngChunk(const std::string& type, const std::string& data) {
  return Be32(static_cast<uint32_t>(data.size())) + type + data + Be32(Crc32(type + data));
}

// A PNG header (signature, IHDR, an empty IDAT) claiming width x height.
std::string PngHeader(uint32_t width, uint32_t height) {
  const std::string ihdr = Be32(width) + Be32(height) + std::string("\x08\x02\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + PngChunk("IHDR", ihdr) + PngChunk("IDAT", "");
}

TEST(ImageSizeTest, HeaderOnlyPngAndSizeLimit) {
  ScratchDir dir;
  EXPECT_EQ(ReadImageSize(dir.Write("ok.png", PngHeader(3000, 2))), (ImageSize{3000, 2}));
  const std::string huge = dir.Write("huge.png", PngHeader(2000000, 10));
  ExpectYoloError([&] { ReadImageSize(huge); }, huge, "", {"width 2000000", "1000000"});
}

TEST(ImageSizeTest, Errors) {
  ScratchDir dir;
  const std::string bmp = dir.Write("a.bmp", "BM");
  ExpectYoloError([&] { ReadImageSize(bmp); }, bmp, "", {".jpg", ".jpeg", ".png"});
  const std::string jpeg = ReadBytes(SampleImage("dash_013.jpg"));
  const std::string truncated = dir.Write("cut.jpg", jpeg.substr(0, 100));
  ExpectYoloError([&] { ReadImageSize(truncated); }, truncated, "", {"JPEG", "truncated"});
  const std::string png = ReadBytes(SampleImage("dash_000.png"));
  const std::string cut_png = dir.Write("cut.png", png.substr(0, 20));
  ExpectYoloError([&] { ReadImageSize(cut_png); }, cut_png, "", {"PNG", "truncated"});
  std::string bad_crc = png;
  bad_crc[20] ^= 0x40;  // inside IHDR's data
  const std::string crc = dir.Write("crc.png", bad_crc);
  ExpectYoloError([&] { ReadImageSize(crc); }, crc, "", {"PNG", "CRC"});
  const std::string text = dir.Write("text.png", "hello world");
  ExpectYoloError([&] { ReadImageSize(text); }, text, "byte 0", {"neither a JPEG nor a PNG", "0x68"});
  const std::string empty = dir.Write("empty.jpg", "");
  ExpectYoloError([&] { ReadImageSize(empty); }, empty, "", {"empty"});
  // A JPEG start without a frame header: libjpeg's own message.
  const std::string no_frame = dir.Write("noframe.jpg", std::string("\xFF\xD8\xFF\xD9", 4));
  ExpectYoloError([&] { ReadImageSize(no_frame); }, no_frame, "", {"JPEG"});
  fs::create_directories(dir.path() / "folder.png");
  const std::string folder = (dir.path() / "folder.png").string();
  ExpectYoloError([&] { ReadImageSize(folder); }, folder, "", {"directory"});
  const std::string missing = (dir.path() / "missing.png").string();
  ExpectYoloError([&] { ReadImageSize(missing); }, missing, "", {"cannot open"});
}

// ---- labels ----

// data/labels/test and data/images/test in a scratch directory.
class YoloDataset : public ::testing::Test {
 protected:
  std::string Label(const std::string& stem, const std::string& content) {
    return dir_.Write("data/labels/test/" + stem + ".txt", content);
  }
  void Image(const std::string& file, const std::string& sample) {
    fs::create_directories(dir_.path() / "data/images/test");
    fs::copy_file(SampleImage(sample), dir_.path() / "data/images/test" / file);
  }
  std::string LabelsDir() const { return (dir_.path() / "data/labels/test").string(); }
  std::string ImagesDir() const { return (dir_.path() / "data/images/test").string(); }

  ScratchDir dir_;
};

TEST_F(YoloDataset, NormalisedBoxesBecomePixelsOnTheImagesOwnSize) {
  Label("a", "0 0.5 0.5 0.25 0.5\n2 0.1 0.2 0.2 0.4\n");  // 640 x 480
  Image("a.png", "dash_000.png");
  Label("b", "1 0.5 0.5 1 1\r\n\r\n  \t\n1\t0.25  0.75 0.5 0.5");  // CRLF, blanks, tabs, no final LF
  Image("b.jpg", "dash_013.jpg");  // 1280 x 720
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  EXPECT_EQ(gt.source, GroundTruthSource::kYolo);
  EXPECT_EQ(gt.path, LabelsDir());
  ASSERT_THAT(KeysOf(gt), ElementsAre("a", "b"));
  EXPECT_EQ(gt.images()[0].width, 640);
  EXPECT_EQ(gt.images()[0].height, 480);
  EXPECT_EQ(gt.images()[0].scene, "");
  EXPECT_FALSE(gt.images()[0].id.has_value());
  EXPECT_EQ(gt.images()[1].width, 1280);
  EXPECT_EQ(gt.images()[1].height, 720);
  const std::vector<Detection> a = BoxesOf(gt, 0);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a[0].box.x, 240);
  EXPECT_DOUBLE_EQ(a[0].box.y, 120);
  EXPECT_DOUBLE_EQ(a[0].box.w, 160);
  EXPECT_DOUBLE_EQ(a[0].box.h, 240);
  EXPECT_EQ(a[0].label, 0);
  EXPECT_EQ(a[0].score, 1.0);
  EXPECT_EQ(a[0].area, -1.0);
  EXPECT_FALSE(a[0].ignore);
  EXPECT_FALSE(a[0].crowd);
  EXPECT_NEAR(a[1].box.x, 0, 1e-12);
  EXPECT_NEAR(a[1].box.y, 0, 1e-12);
  EXPECT_DOUBLE_EQ(a[1].box.w, 128);
  EXPECT_DOUBLE_EQ(a[1].box.h, 192);
  EXPECT_EQ(a[1].label, 2);
  const std::vector<Detection> b = BoxesOf(gt, 1);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].box, (Box{0, 0, 1280, 720}));
  EXPECT_EQ(b[1].box, (Box{0, 360, 640, 360}));
  // No names file: the indices up to the largest class seen.
  EXPECT_THAT(gt.class_names, ElementsAre("0", "1", "2"));
  EXPECT_TRUE(gt.notes.empty());
}

TEST_F(YoloDataset, EmptyLabelFileIsAnImageWithoutObjects) {
  Label("empty", "");
  Image("empty.png", "dash_002.png");
  Label("blank", "\n  \n");
  Image("blank.png", "dash_002.png");
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  ASSERT_EQ(gt.NumImages(), 2u);
  EXPECT_EQ(gt.NumBoxes(), 0u);
  EXPECT_EQ(gt.images()[1].width, 416);
  EXPECT_TRUE(gt.class_names.empty());
}

TEST_F(YoloDataset, ImagesInByteOrderOfStemsAnyExtensionCase) {
  for (const std::string stem : {"b", "a", "B", "a10", "a9", "vid_4_580", "vid_4_60"}) Label(stem, "");
  Image("b.JPG", "dash_013.jpg");
  Image("a.jpeg", "dash_001.jpg");
  Image("B.Png", "dash_000.png");
  Image("a10.png", "dash_000.png");
  Image("a9.PNG", "dash_000.png");
  Image("vid_4_580.jpg", "dash_001.jpg");
  Image("vid_4_60.jpg", "dash_001.jpg");
  Image("unlabelled.jpg", "dash_001.jpg");  // no label file: an image without objects
  dir_.Write("data/labels/test/classes.txt", "car\n");  // not a label file
  dir_.Write("data/labels/test/notes.md", "x");
  fs::create_directories(dir_.path() / "data/labels/test/sub.txt");
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  EXPECT_THAT(KeysOf(gt), ElementsAre("B", "a", "a10", "a9", "b", "unlabelled", "vid_4_580", "vid_4_60"));
  EXPECT_EQ(gt.images()[4].width, 1280);
  EXPECT_EQ(gt.FindByKey("a9").value_or(99), 3u);
  EXPECT_TRUE(gt.BoxesOf(*gt.FindByKey("unlabelled")).empty());
}

TEST_F(YoloDataset, ImagesDirectoryOption) {
  dir_.Write("flat/x.txt", "0 0.5 0.5 0.5 0.5\n");
  fs::create_directories(dir_.path() / "pictures");
  fs::copy_file(SampleImage("dash_000.png"), dir_.path() / "pictures/x.png");
  const std::string labels = (dir_.path() / "flat").string();
  ExpectYoloError([&] { ReadYoloLabels(labels); }, labels, "", {"labels", "images"});
  YoloReadOptions options;
  options.images_dir = (dir_.path() / "pictures").string();
  const GroundTruthSet gt = ReadYoloLabels(labels, options);
  ASSERT_EQ(gt.NumImages(), 1u);
  EXPECT_EQ(BoxesOf(gt, 0)[0].box, (Box{160, 120, 320, 240}));
}

TEST(YoloImagesDirTest, LastLabelsComponentBecomesImages) {
  EXPECT_EQ(YoloImagesDir("data/labels/test"), "data/images/test");
  EXPECT_EQ(YoloImagesDir("/d/labels"), "/d/images");
  EXPECT_EQ(YoloImagesDir("labels/x/labels/val"), "labels/x/images/val");
  EXPECT_EQ(YoloImagesDir("data/labels/test/"), "data/images/test/");
  EXPECT_EQ(YoloImagesDir("data/mylabels/labels2/test/labels"), "data/mylabels/labels2/test/images");
  EXPECT_THROW(YoloImagesDir("/nothing/here"), InputError);
}

TEST_F(YoloDataset, MissingOrAmbiguousImage) {
  const std::string label = Label("lost", "0 0.5 0.5 0.1 0.1\n");
  Image("other.png", "dash_000.png");
  ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, label, "", {"no image lost.jpg", ImagesDir()});
  Image("lost.png", "dash_000.png");
  Image("lost.JPG", "dash_013.jpg");
  ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, label, "", {"lost.JPG", "lost.png", "two images"});
}

TEST_F(YoloDataset, MissingDirectories) {
  const std::string labels = LabelsDir();
  ExpectYoloError([&] { ReadYoloLabels(labels); }, labels, "", {"expected a directory"});
  fs::create_directories(labels);
  ExpectYoloError([&] { ReadYoloLabels(labels); }, labels, "", {"no .txt label file"});
  Label("a", "");
  ExpectYoloError([&] { ReadYoloLabels(labels); }, ImagesDir(), "", {"expected the directory of the images"});
}

TEST_F(YoloDataset, EveryKindOfBadLineNamesTheFileAndLine) {
  Image("a.png", "dash_000.png");
  const std::string good = "0 0.5 0.5 0.1 0.1\n";
  struct Case {
    std::string line;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"0 0.5 0.5 0.1", {"expected 5 fields", "found 4"}},
      {"0 0.5 0.5 0.1 0.1 0.9", {"expected 5 fields", "found 6"}},
      {"0 0.1 0.1 0.2 0.1 0.3 0.3 0.2", {"expected 5 fields", "found 8"}},  // a polygon
      {"0 abc 0.5 0.1 0.1", {"cx must be a number", "\"abc\""}},
      {"0 0.5 0.5 0.1 0.1x", {"h must be a number"}},
      {"0 0.5 0.5 , 0.1", {"w must be a number"}},
      {"-1 0.5 0.5 0.1 0.1", {"class must be a non-negative integer", "\"-1\""}},
      {"1.0 0.5 0.5 0.1 0.1", {"class must be a non-negative integer", "\"1.0\""}},
      {"car 0.5 0.5 0.1 0.1", {"class must be a non-negative integer"}},
      {"100000 0.5 0.5 0.1 0.1", {"below 100000"}},
      {"0 nan 0.5 0.1 0.1", {"cx must be finite"}},
      {"0 0.5 inf 0.1 0.1", {"cy must be finite"}},
      {"0 0.5 0.5 1e400 0.1", {"w must be finite"}},
      {"0 1.5 0.5 0.1 0.1", {"cx must lie in [0, 1]", "\"1.5\""}},
      {"0 0.5 -0.25 0.1 0.1", {"cy must lie in [0, 1]"}},
      {"0 0.5 0.5 1.00000001 0.1", {"w must lie in [0, 1]"}},
      {"0 0.5 0.5 -0.1 0.1", {"w must not be negative"}},
      {"0 0.5 0.5 0.1 -1e-12", {"h must not be negative"}},
  };
  for (const Case& c : cases) {
    const std::string label = Label("a", good + "\n" + c.line + "\n" + good);
    ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, label, "line 3", c.expected);
  }
}

TEST_F(YoloDataset, RoundingSlackAndNumberForms) {
  Image("a.png", "dash_000.png");
  Label("a", "0 1.0000000005 -5e-10 +0.5 1e0\n0 0 0 1e-400 0\n");
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  ASSERT_EQ(gt.NumBoxes(), 2u);
  EXPECT_DOUBLE_EQ(BoxesOf(gt, 0)[0].box.w, 320);
  EXPECT_DOUBLE_EQ(BoxesOf(gt, 0)[0].box.h, 480);
  EXPECT_EQ(BoxesOf(gt, 0)[1].box, (Box{0, 0, 0, 0}));
}

TEST_F(YoloDataset, ClassOutsideTheNames) {
  Image("a.png", "dash_000.png");
  const std::string label = Label("a", "1 0.5 0.5 0.1 0.1\n3 0.5 0.5 0.1 0.1\n");
  YoloReadOptions options;
  options.names_path = dir_.Write("data/classes.txt", "car\nbus\ntruck\n");
  ExpectYoloError([&] { ReadYoloLabels(LabelsDir(), options); }, label, "line 2",
                   {"class 3 has no name", options.names_path, "3 names"});
  Label("a", "1 0.5 0.5 0.1 0.1\n");
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir(), options);
  EXPECT_THAT(gt.class_names, ElementsAre("car", "bus", "truck"));  // every name, with boxes or not
  EXPECT_EQ(BoxesOf(gt, 0)[0].label, 1);
}

TEST_F(YoloDataset, RepeatedRowsAreKeptWithANote) {
  Image("a.png", "dash_000.png");
  Image("b.png", "dash_000.png");
  // Equal as float32 (Ultralytics' comparison), not as double.
  Label("a", "0 0.5 0.5 0.1 0.1\n1 0.5 0.5 0.1 0.1\n0 0.50000000001 0.5 0.1 0.1\n");
  Label("b", "0 0.5 0.5 0.1 0.1\n0 0.5 0.5 0.1 0.1\n");
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  EXPECT_EQ(gt.NumBoxes(), 5u);
  ASSERT_EQ(gt.notes.size(), 1u);
  EXPECT_THAT(gt.notes[0], HasSubstr("2 YOLO label files"));
  EXPECT_THAT(gt.notes[0], HasSubstr((fs::path(LabelsDir()) / "a.txt").string() + " line 3 repeats line 1"));
}

TEST_F(YoloDataset, HugeAndNonRegularLabelFilesAreRefused) {
  Image("a.png", "dash_000.png");
  const std::string label = Label("a", "");
  fs::resize_file(label, static_cast<uintmax_t>(kMaxYoloTextFileBytes) + 1);  // sparse
  ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, label, "", {"bytes", "67108864"});
  fs::remove(label);
  fs::create_symlink(ImagesDir(), label);  // a link to a directory: not read
  const std::string names = (dir_.path() / "data").string();
  YoloReadOptions options;
  options.names_path = names;
  ExpectYoloError([&] { ReadYoloLabels(LabelsDir(), options); }, names, "", {"directory"});
}

TEST_F(YoloDataset, ManyFilesReadInParallelReportTheFirstBadOneInOrder) {
  const std::string png = PngHeader(100, 50);
  for (int i = 0; i < 600; ++i) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "img_%04d", i);
    Label(stem, "0 0.5 0.5 0.5 0.5\n1 0.25 0.25 0.5 0.5\n");
    dir_.Write(std::string("data/images/test/") + stem + ".png", png);
  }
  const GroundTruthSet gt = ReadYoloLabels(LabelsDir());
  ASSERT_EQ(gt.NumImages(), 600u);
  ASSERT_EQ(gt.NumBoxes(), 1200u);
  for (size_t i = 0; i < 600; ++i) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "img_%04zu", i);
    ASSERT_EQ(gt.images()[i].key, stem);
    ASSERT_EQ(BoxesOf(gt, i)[1].box, (Box{0, 0, 50, 25}));
    ASSERT_EQ(BoxesOf(gt, i)[1].label, 1);
  }
  // Three bad files: whichever thread meets which first, the error is the
  // one a reading in order meets first.
  for (int run = 0; run < 5; ++run) {
    Label("img_0590", "0 0.5 0.5 0.5\n");
    Label("img_0333", "0 0.5 0.5 0.5 0.5\n0 0.5 0.5 0.5 2\n");
    const std::string first = Label("img_0201", "\n\n0 0.5 0.5 0.5 x\n");
    ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, first, "line 3", {"h must be a number"});
    fs::remove(dir_.path() / "data/images/test/img_0201.png");
    fs::remove(dir_.path() / "data/images/test/img_0333.png");
    Label("img_0201", "0 0.5 0.5 0.5 0.5\n");
    ExpectYoloError([&] { ReadYoloLabels(LabelsDir()); }, (fs::path(LabelsDir()) / "img_0201.txt").string(), "",
                     {"no image img_0201"});
    dir_.Write("data/images/test/img_0201.png", png);
    dir_.Write("data/images/test/img_0333.png", png);
  }
}

// ---- names ----

TEST(YoloNamesTest, DataYamlWithAList) {
  ScratchDir dir;
  const std::string path = dir.Write("data.yaml",
                                     "path: .\ntrain: images/train\nval: images/test\n"
                                     "names:\n  - person\n  - car\n  - bus\n  - truck\n");
  EXPECT_THAT(ReadYoloNames(path), ElementsAre("person", "car", "bus", "truck"));
  const std::string flow = dir.Write("flow.yml", "nc: 2\nnames: [car, 'traffic light']\n");
  EXPECT_THAT(ReadYoloNames(flow), ElementsAre("car", "traffic light"));
}

TEST(YoloNamesTest, DataYamlWithAMap) {
  ScratchDir dir;
  const std::string path = dir.Write("data.YAML",
                                     "path: ../datasets/vehicles\ntrain: images/train\nval: images/test\n"
                                     "names:\n  2: truck\n  0: car\n  1: bus\n");
  EXPECT_THAT(ReadYoloNames(path), ElementsAre("car", "bus", "truck"));
}

TEST(YoloNamesTest, DataYamlErrors) {
  ScratchDir dir;
  const std::string gap = dir.Write("gap.yaml", "names:\n  0: car\n  2: truck\n  4: bus\n");
  ExpectYoloError([&] { ReadYoloNames(gap); }, gap, "line 2", {"0..4", "missing 1, 3"});
  const std::string twice = dir.Write("twice.yaml", "names:\n  0: car\n  1: bus\n  0: truck\n");
  ExpectYoloError([&] { ReadYoloNames(twice); }, twice, "line 4", {"index 0 appears twice"});
  const std::string key = dir.Write("key.yaml", "names:\n  0: car\n  one: bus\n");
  ExpectYoloError([&] { ReadYoloNames(key); }, key, "line 3", {"class indices", "\"one\""});
  const std::string none = dir.Write("none.yaml", "path: .\nnc: 3\n");
  ExpectYoloError([&] { ReadYoloNames(none); }, none, "", {"no names: entry"});
  const std::string scalar = dir.Write("scalar.yaml", "names: car\n");
  ExpectYoloError([&] { ReadYoloNames(scalar); }, scalar, "line 1", {"a list or a map"});
  const std::string nested = dir.Write("nested.yaml", "names:\n  - car\n  - [bus]\n");
  ExpectYoloError([&] { ReadYoloNames(nested); }, nested, "line 3", {"names[1] must be a name"});
  const std::string nc = dir.Write("nc.yaml", "nc: 3\nnames: [car, bus]\n");
  ExpectYoloError([&] { ReadYoloNames(nc); }, nc, "line 1", {"nc:", "2 names"});
  const std::string empty = dir.Write("empty.yaml", "names: []\n");
  ExpectYoloError([&] { ReadYoloNames(empty); }, empty, "line 1", {"no name"});
  const std::string broken = dir.Write("broken.yaml", "names:\n  - car\n  - [bus\n");
  try {
    ReadYoloNames(broken);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(broken));
    EXPECT_THAT(e.where(), HasSubstr("line "));
    EXPECT_THAT(e.what(), HasSubstr("malformed YAML"));
  }
  const std::string list = dir.Write("list.yaml", "- a\n- b\n");
  ExpectYoloError([&] { ReadYoloNames(list); }, list, "line 1", {"mapping"});
}

// Plain names are str() of what PyYAML's safe_load (YAML 1.1, as
// Ultralytics reads data.yaml) makes of them; quoted ones are kept as written.
TEST(YoloNamesTest, DataYamlPlainNamesAsPyYamlReadsThem) {
  ScratchDir dir;
  const std::string numbers = dir.Write(
      "numbers.yaml",
      "names: [007, 0x1F, 0b101, +3, -0, 1_000, 1:30, 12345678901234567890123, '007', \"0x1F\", 1e3, 1.5e3]\n");
  EXPECT_THAT(ReadYoloNames(numbers), ElementsAre("7", "31", "5", "3", "0", "1000", "90", "12345678901234567890123",
                                                  "007", "0x1F", "1e3", "1.5e3"));
  const std::string floats = dir.Write(
      "floats.yaml", "names: [1.50, .5, 1., 1.0e+3, 1.0e+16, 1.5e-7, 0.0001, -0.0, .inf, -.Inf, .NaN, 1_0.5, 1:30.5, 1.0e-999]\n");
  EXPECT_THAT(ReadYoloNames(floats), ElementsAre("1.5", "0.5", "1.0", "1000.0", "1e+16", "1.5e-07", "0.0001", "-0.0",
                                                 "inf", "-inf", "nan", "10.5", "90.5", "0.0"));
  EXPECT_THAT(ReadYoloNames(dir.Write("bools.yaml", "names: [yes, Off, y, 'true', 2020-01-31]\n")),
              ElementsAre("True", "False", "y", "true", "2020-01-31"));
  // Map keys as PyYAML reads them: 010 is octal 8; a quoted "1" is int("1").
  EXPECT_THAT(ReadYoloNames(dir.Write("keys.yaml", "names:\n  0x0: car\n  '1': bus\n  2: truck\n")),
              ElementsAre("car", "bus", "truck"));
  const std::string octal = dir.Write("octal.yaml", "names:\n  0: car\n  010: bus\n");
  ExpectYoloError([&] { ReadYoloNames(octal); }, octal, "line 2", {"0..8", "missing 1, 2"});
  // nc: the integer PyYAML reads; a quoted "2" is not 2 to Ultralytics.
  EXPECT_THAT(ReadYoloNames(dir.Write("nc.yaml", "nc: 0x2\nnames: [car, bus]\n")), ElementsAre("car", "bus"));
  const std::string nc = dir.Write("nc_quoted.yaml", "nc: '2'\nnames: [car, bus]\n");
  ExpectYoloError([&] { ReadYoloNames(nc); }, nc, "line 1", {"nc:", "2 names"});
  // A byte-order mark, CR LF and a carriage return alone end lines as in PyYAML.
  EXPECT_THAT(ReadYoloNames(dir.Write("bom.yaml", "\xEF\xBB\xBFnames:\r\n- car\r- 'bus'\r\n")),
              ElementsAre("car", "bus"));
  // Block scalars without keep or indentation indicators, anchors and aliases.
  EXPECT_THAT(ReadYoloNames(dir.Write("verbatim.yaml", "names: [!<tag:yaml.org,2002:str> 1.50, !!str yes]\n")),
              ElementsAre("1.50", "yes"));
  EXPECT_THAT(ReadYoloNames(dir.Write("block.yaml", "a: &n car\nnames:\n- *n\n- |-\n  bus\n- >\n  big\n  truck\n")),
              ElementsAre("car", "bus", "big truck\n"));
}

// What PyYAML refuses, or libyaml's scanner would read otherwise than
// PyYAML's, is refused with its place; the rest is read as PyYAML reads it.
TEST(YoloNamesTest, DataYamlRefusedWherePyYamlReadsItOtherwise) {
  // Each case as PyYAML 6.0's safe_load reads it (Debian's python3-yaml):
  // read alike, or refused where PyYAML refuses it, or where libyaml's
  // scanner and PyYAML's part (tabs, tags, ? in flow, block headers).
  ScratchDir dir;
  const auto refused = [&](const std::string& name, const std::string& text, const std::string& where,
                           const std::vector<std::string>& expected) {
    const std::string path = dir.Write(name, text);
    ExpectYoloError([&] { ReadYoloNames(path); }, path, where, expected);
  };
  const auto read = [&](const std::string& name, const std::string& text) { return ReadYoloNames(dir.Write(name, text)); };
  refused("tab.yaml", "names:\n-\tcar\n", "line 2, column 2", {"a tab character"});
  refused("tab_before_comment.yaml", "names: [car]\t# x\n", "line 1, column 13", {"a tab character"});
  EXPECT_THAT(read("tab_quoted.yaml", "names: [\"a\tb\", 'c\td']\n"), ElementsAre("a\tb", "c\td"));
  EXPECT_THAT(read("nel.yaml", "names: [ca\xC2\x85r]\n"), ElementsAre("ca r"));  // a YAML 1.1 line break
  refused("control.yaml", "names: [ca\x01r]\n", "line 1, column 11", {"control character"});
  refused("not_utf8.yaml", "names: [ca\xFFr]\n", "line 1, column 11", {"not UTF-8"});
  EXPECT_THAT(read("directive.yaml", "%YAML 1.1\n---\nnames: [car]\n"), ElementsAre("car"));
  refused("two_documents.yaml", "names: [car]\n---\nnames: [bus]\n", "line 2, column 1", {"a second YAML document"});
  refused("leading_comma.yaml", ",'names':\n- car\n", "line 1, column 1", {"malformed YAML"});
  refused("tag.yaml", "names: [!!float 1, bus]\n", "line 1, column 9", {"the tag"});
  refused("local_tag.yaml", "names: [car]\nx: !foo 1\n", "line 2, column 4", {"the tag \"!foo\""});
  // `!` resolves its scalar as if plain, quoted or not, empty too.
  EXPECT_THAT(read("non_specific.yaml", "names: [! yes, bus]\n"), ElementsAre("True", "bus"));
  EXPECT_THAT(read("non_specific_anchored.yaml", "names: [&a ! 'yes', bus]\n"), ElementsAre("True", "bus"));
  refused("non_specific_empty.yaml", "names:\n- car\n- !\n", "line 3", {"names[1] is empty", "None"});
  refused("anchor.yaml", "names: [&a.b car, bus]\n", "line 1, column 11", {"malformed YAML", "anchor"});
  refused("anchor_twice.yaml", "names: [&a car, &a bus]\n", "line 1, column 17", {"\"a\" is given twice"});
  refused("alias_unknown.yaml", "names: [car, *b]\n", "line 1, column 14", {"has no anchor"});
  EXPECT_THAT(read("alias.yaml", "x: &c truck\nnames: [car, *c]\n"), ElementsAre("car", "truck"));
  refused("null_name.yaml", "names: [car, ~]\n", "line 1", {"names[1] is empty", "None"});
  refused("timestamp.yaml", "names: [car, 2001-12-14t21:59:43.10-05:00]\n", "line 1", {"names[1]", "date and time"});
  refused("bad_date.yaml", "names: [car]\nday: 2020-02-30\n", "line 2, column 6", {"as a date"});
  refused("value.yaml", "names: [car, =]\n", "line 1, column 14", {"plain ="});
  refused("merge.yaml", "base: &b {names: [car]}\n<<: *b\n", "line 2, column 1", {"plain <<"});
  refused("list_key.yaml", "names: [car]\n? [a]\n: b\n", "line 2, column 3", {"a list or a map as a key"});
  refused("empty_key.yaml", "names: [car]\n: b\n", "line 2, column 1", {"malformed YAML"});
  EXPECT_THAT(read("null_key.yaml", "names: [car]\n~: b\n"), ElementsAre("car"));
  refused("no_colon.yaml", "names: [car]\nnc 1\n", "line 3, column 1", {"malformed YAML", "':'"});
  refused("indent.yaml", "names:\n[car]\n", "line 3, column 1", {"malformed YAML"});
  refused("explicit_key.yaml", "?\nnames\n: [car]\n", "line 3, column 1", {"malformed YAML"});
  refused("unclosed.yaml", "names: [car]\nx: \"bus\n", "line 3, column 1", {"malformed YAML", "quoted scalar"});
  EXPECT_THAT(read("keep.yaml", "names:\n- |+\n  car\n\n"), ElementsAre("car\n\n"));
  EXPECT_THAT(read("indicator.yaml", "names:\n - >1\n    car\n"), ElementsAre("  car\n"));
  EXPECT_THAT(read("escape.yaml", "names: [\"car\\N\", \"a\\_b\"]\n"), ElementsAre("car\xC2\x85", "a\xC2\xA0" "b"));
  refused("flow_colon.yaml", "names: [car, :30]\n", "line 1, column 14", {"malformed YAML"});
  EXPECT_THAT(read("block_colon.yaml", "names:\n- :30\n- ?x\n"), ElementsAre(":30", "?x"));
  refused("flow_question.yaml", "names: [car? x, bus]\n", "line 1, column 9", {"a ? inside a plain name"});
  refused("tag_quote.yaml", "names:\n- !\"x a\n- bus\"\n", "line 2, column 4", {"malformed YAML"});
  refused("tag_comma.yaml", "names: [!,x, bus]\n", "line 1, column 9", {"a tag with a character"});
  EXPECT_THAT(read("verbatim_tag.yaml", "names: [!<tag:yaml.org,2002:str> 1, bus]\n"), ElementsAre("1", "bus"));
  refused("block_header.yaml", "names:\n- |#c\n- bus\n", "line 2, column 3", {"block scalar header"});
  refused("empty_entry.yaml", "names: [car, , bus]\n", "line 1, column 14", {"malformed YAML"});
  refused("bom_line.yaml", "names: [car]\n\xEF\xBB\xBFnc: 1\n", "line 2, column 1", {"byte-order mark"});
  // Map keys as Python's int() takes them: 0.0 is 0, '1' is 1, yes is 1
  // (an index twice is refused, as a repeated key).
  EXPECT_THAT(read("float_key.yaml", "names:\n  0.0: car\n  '1': bus\n"), ElementsAre("car", "bus"));
  refused("bool_key.yaml", "names:\n  0: car\n  '1': bus\n  yes: truck\n", "line 4", {"index 1 appears twice"});
  refused("twice_top.yaml", "names: [car]\nnames: [bus]\n", "line 2", {"the key \"names\" appears twice"});
}

TEST(YoloNamesTest, ClassesTxt) {
  ScratchDir dir;
  EXPECT_THAT(ReadYoloNames(dir.Write("classes.txt", "truck\ncar\nbus\n")), ElementsAre("truck", "car", "bus"));
  EXPECT_THAT(ReadYoloNames(dir.Write("crlf.txt", "\xEF\xBB\xBFtruck\r\ncar \r\nbus\r\n\r\n\n  \n")),
              ElementsAre("truck", "car", "bus"));
  EXPECT_THAT(ReadYoloNames(dir.Write("names", "traffic light")), ElementsAre("traffic light"));
  const std::string gap = dir.Write("gap.txt", "truck\n\ncar\n");
  ExpectYoloError([&] { ReadYoloNames(gap); }, gap, "line 2", {"empty class name (class 1)"});
  const std::string empty = dir.Write("empty.txt", "\n\n");
  ExpectYoloError([&] { ReadYoloNames(empty); }, empty, "", {"no class name"});
}

// ---- predictions ----

TEST(YoloPredictionsTest, RowsInStemAndFileOrder) {
  ScratchDir dir;
  dir.Write("b.txt", "2 0.5 0.5 0.25 0.5 0.875\n\n0 0.1 0.2 0.3 0.4 0.5\n");
  dir.Write("a.txt", "1 0.5 0.5 1 1 1\n");
  dir.Write("c.txt", "");
  dir.Write("classes.txt", "car\n");
  std::vector<std::string> files;
  const std::vector<YoloPrediction> rows = ReadYoloPredictionDirectory(dir.path().string(), &files);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].stem, "a");
  EXPECT_EQ(rows[0].class_index, 1);
  EXPECT_EQ(rows[0].conf, 1.0);
  EXPECT_EQ(rows[0].line, 1);
  EXPECT_EQ(rows[1].stem, "b");
  EXPECT_EQ(rows[1].class_index, 2);
  EXPECT_EQ(rows[1].cx, 0.5);
  EXPECT_EQ(rows[1].w, 0.25);
  EXPECT_EQ(rows[1].h, 0.5);
  EXPECT_EQ(rows[1].conf, 0.875);
  EXPECT_EQ(rows[2].stem, "b");
  EXPECT_EQ(rows[2].line, 3);
  EXPECT_EQ(rows[2].cy, 0.2);
  EXPECT_THAT(files, ElementsAre((dir.path() / "a.txt").string(), (dir.path() / "b.txt").string(),
                                 (dir.path() / "c.txt").string()));
  ScratchDir none;
  EXPECT_TRUE(ReadYoloPredictionDirectory(none.path().string(), &files).empty());
  EXPECT_TRUE(files.empty());
}

TEST(YoloPredictionsTest, BadLines) {
  ScratchDir dir;
  const std::string path = dir.Write("a.txt", "0 0.5 0.5 0.1 0.1 0.9\n0 0.5 0.5 0.1 0.1\n");
  ExpectYoloError([&] { ReadYoloPredictionDirectory(dir.path().string(), nullptr); }, path, "line 2",
                   {"expected 6 fields", "save_conf"});
  dir.Write("a.txt", "0 0.5 0.5 0.1 0.1 1.5\n");
  ExpectYoloError([&] { ReadYoloPredictionDirectory(dir.path().string(), nullptr); }, path, "line 1",
                   {"conf must lie in [0, 1]"});
  dir.Write("a.txt", "x 0.5 0.5 0.1 0.1 0.5\n");
  ExpectYoloError([&] { ReadYoloPredictionDirectory(dir.path().string(), nullptr); }, path, "line 1",
                   {"class must be"});
  const std::string missing = (dir.path() / "nope").string();
  ExpectYoloError([&] { ReadYoloPredictionDirectory(missing, nullptr); }, missing, "", {"expected a directory"});
}

TEST(YoloPredictionsTest, ManyFilesKeepStemAndRowOrder) {
  ScratchDir dir;
  for (int i = 599; i >= 0; --i) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "p%03d", i);
    dir.Write(std::string(stem) + ".txt", std::to_string(i % 7) + " 0.5 0.5 0.1 0.1 0.25\n\n3 0.5 0.5 0.1 0.1 0.75\n");
  }
  std::vector<std::string> files;
  const std::vector<YoloPrediction> rows = ReadYoloPredictionDirectory(dir.path().string(), &files);
  ASSERT_EQ(rows.size(), 1200u);
  ASSERT_EQ(files.size(), 600u);
  for (size_t i = 0; i < 600; ++i) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "p%03zu", i);
    ASSERT_EQ(rows[2 * i].stem, stem);
    ASSERT_EQ(rows[2 * i].class_index, static_cast<int>(i % 7));
    ASSERT_EQ(rows[2 * i].line, 1);
    ASSERT_EQ(rows[2 * i + 1].conf, 0.75);
    ASSERT_EQ(rows[2 * i + 1].line, 3);
    ASSERT_EQ(files[i], (dir.path() / (std::string(stem) + ".txt")).string());
  }
}

// ---- the conformance cases: the same boxes as their COCO form ----

void ExpectSameAsCoco(const std::string& case_name) {
  SCOPED_TRACE(case_name);
  const std::string root = DataPath("multiclass/" + case_name);
  YoloReadOptions options;
  options.names_path = root + "/yolo/classes.txt";
  const GroundTruthSet gt = ReadYoloLabels(root + "/yolo/labels/test", options);

  nlohmann::json coco;
  std::ifstream(root + "/gt_coco.json") >> coco;
  std::map<int64_t, std::string> category_name;
  for (const auto& c : coco["categories"]) category_name[c["id"].get<int64_t>()] = c["name"].get<std::string>();
  std::map<int64_t, std::vector<nlohmann::json>> annotations;  // by image id, in file order
  for (const auto& a : coco["annotations"]) annotations[a["image_id"].get<int64_t>()].push_back(a);

  // Every COCO category is a YOLO name (the order differs on purpose).
  std::vector<std::string> coco_names, yolo_names = gt.class_names;
  for (const auto& [id, name] : category_name) coco_names.push_back(name);
  std::sort(coco_names.begin(), coco_names.end());
  std::sort(yolo_names.begin(), yolo_names.end());
  EXPECT_EQ(yolo_names, coco_names);
  EXPECT_EQ(gt.class_names, ReadYoloNames(options.names_path));

  ASSERT_EQ(gt.NumImages(), coco["images"].size());
  size_t boxes = 0;
  for (const auto& image : coco["images"]) {
    std::string key = image["file_name"].get<std::string>();
    key = key.substr(0, key.rfind('.'));
    SCOPED_TRACE(key);
    const std::optional<size_t> i = gt.FindByKey(key);
    ASSERT_TRUE(i.has_value());
    EXPECT_EQ(gt.images()[*i].width, image["width"].get<int>());
    EXPECT_EQ(gt.images()[*i].height, image["height"].get<int>());
    const std::vector<nlohmann::json>& expected = annotations[image["id"].get<int64_t>()];
    const std::vector<Detection> got = BoxesOf(gt, *i);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t k = 0; k < got.size(); ++k) {
      const auto& bbox = expected[k]["bbox"];
      EXPECT_NEAR(got[k].box.x, bbox[0].get<double>(), 1e-6) << "box " << k;
      EXPECT_NEAR(got[k].box.y, bbox[1].get<double>(), 1e-6) << "box " << k;
      EXPECT_NEAR(got[k].box.w, bbox[2].get<double>(), 1e-6) << "box " << k;
      EXPECT_NEAR(got[k].box.h, bbox[3].get<double>(), 1e-6) << "box " << k;
      ASSERT_GE(got[k].label, 0);
      ASSERT_LT(static_cast<size_t>(got[k].label), gt.class_names.size());
      EXPECT_EQ(gt.class_names[static_cast<size_t>(got[k].label)],
                category_name.at(expected[k]["category_id"].get<int64_t>()))
          << "box " << k;
    }
    boxes += got.size();
  }
  EXPECT_EQ(boxes, coco["annotations"].size());
  // Keys in byte order, as the COCO ids ascend.
  EXPECT_TRUE(std::is_sorted(gt.images().begin(), gt.images().end(),
                             [](const ImageInfo& a, const ImageInfo& b) { return a.key < b.key; }));
}

TEST(YoloConformanceTest, Mc01TinyMatchesCoco) { ExpectSameAsCoco("mc_01_tiny"); }
TEST(YoloConformanceTest, Mc09MixedSizesMatchesCoco) { ExpectSameAsCoco("mc_09_mixed_sizes"); }

}  // namespace
}  // namespace avdet
