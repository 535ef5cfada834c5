// CocoGroundTruthParse: a ground-truth file read in parts, on any number of
// threads, reads exactly as ReadCocoGroundTruthInOnePass reads it: the
// same images, boxes, classes and notes, and the same error, whatever the
// order of its members and wherever the cuts fall.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

using testing::ScratchDir;

constexpr size_t kGtSmallChunks = 4096;  // the smallest chunk the parse cuts

struct GtLayout {
  std::vector<std::string> order;  // member names in file order
  std::string separator = ", ";    // between two elements
};

// A ground-truth text of `n` images, 3n annotations (some crowd, some with
// id 0, members a reader skips holding "}, {" in strings and nested arrays
// of objects) and two categories, its members in `layout.order`.
std::string GtPartsText(int n, uint32_t seed, const GtLayout& layout, bool traps = true) {
  std::mt19937 rng(seed);
  std::ostringstream images, annotations;
  images.precision(17);
  annotations.precision(17);
  images << "[";
  for (int i = 1; i <= n; ++i) {
    images << (i > 1 ? layout.separator : "") << R"({"id": )" << i << R"(, "file_name": "s)" << i % 7 << "/img_" << i
           << R"(.jpg", "width": 640, "height": 480})";
  }
  images << "]";
  annotations << "[";
  for (int k = 0; k < 3 * n; ++k) {
    annotations << (k > 0 ? layout.separator : "") << R"({"id": )" << (k % 97 == 5 ? 0 : k + 1)
                << R"(, "image_id": )" << 1 + rng() % n << R"(, "category_id": )" << 1 + rng() % 2
                << R"(, "bbox": [)" << (rng() % 1000) / 7.0 << ", " << (rng() % 1000) / 3.0 << ", " << 1 + rng() % 50
                << ", " << 1 + rng() % 50 << R"(], "iscrowd": )" << (k % 13 == 0 ? 1 : 0);
    if (traps && k % 17 == 3) annotations << R"(, "note": "a }, { b ][ c", "parts": [{"a": 1}, {"b": 2}])";
    annotations << "}";
  }
  annotations << "]";
  std::ostringstream out;
  out << "{";
  for (size_t m = 0; m < layout.order.size(); ++m) {
    const std::string& name = layout.order[m];
    out << (m > 0 ? ",\n " : "") << '"' << name << "\": ";
    if (name == "images") out << images.str();
    if (name == "annotations") out << annotations.str();
    if (name == "categories") out << R"([{"id": 1, "name": "car"}, {"id": 2, "name": "truck"}])";
    if (name == "info") out << R"({"description": "\"annotations\": [ in a string", "annotations": "no"})";
  }
  out << "}\n";
  return out.str();
}

void ExpectSameGroundTruth(const GroundTruthSet& a, const GroundTruthSet& b) {
  ASSERT_EQ(a.NumImages(), b.NumImages());
  ASSERT_EQ(a.NumBoxes(), b.NumBoxes());
  EXPECT_EQ(a.class_names, b.class_names);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.coco_categories, b.coco_categories);
  for (size_t i = 0; i < a.NumImages(); ++i) {
    EXPECT_EQ(a.images()[i].id, b.images()[i].id);
    EXPECT_EQ(a.images()[i].key, b.images()[i].key);
    EXPECT_EQ(a.images()[i].scene, b.images()[i].scene);
    EXPECT_EQ(a.images()[i].width, b.images()[i].width);
    const auto da = a.BoxesOf(i), db = b.BoxesOf(i);
    ASSERT_EQ(da.size(), db.size()) << "image " << i;
    for (size_t k = 0; k < da.size(); ++k) {
      EXPECT_EQ(da[k].box.x, db[k].box.x);
      EXPECT_EQ(da[k].box.y, db[k].box.y);
      EXPECT_EQ(da[k].box.w, db[k].box.w);
      EXPECT_EQ(da[k].box.h, db[k].box.h);
      EXPECT_EQ(da[k].label, db[k].label);
      EXPECT_EQ(da[k].crowd, db[k].crowd);
    }
  }
}

// Reads `path` in parts on `threads` threads.
// *in_parts: whether the parts were put together (not read in one pass).
GroundTruthSet ReadInParts(const std::string& path, int threads, size_t* parts = nullptr, bool* in_parts = nullptr) {
  CocoGroundTruthParse parse(path, kGtSmallChunks);
  if (parts) *parts = parse.NumParts();
  ParallelFor(static_cast<size_t>(threads), threads, [&](size_t) {
    while (parse.ParseNext()) {
    }
  });
  GroundTruthSet out = parse.Take();
  if (in_parts) *in_parts = parse.ReadInParts();
  return out;
}

TEST(CocoGroundTruthParse, EveryLayoutReadsAsOnePass) {
  ScratchDir dir;
  const std::vector<GtLayout> layouts = {
      {{"images", "annotations", "categories"}},  // pycocotools, most writers
      {{"info", "categories", "images", "annotations"}},  // CVAT, Roboflow: annotations last
      // Annotations first, a long member after them: the last cut falls in
      // the images, so the guess fails and the file is read in one pass.
      {{"annotations", "images", "categories"}},
      {{"images", "annotations", "categories"}, ",\n    "},  // indented
  };
  for (size_t l = 0; l < layouts.size(); ++l) {
    for (bool traps : {false, true}) {
      const std::string path =
          dir.Write("gt" + std::to_string(l) + ".json", GtPartsText(300, 7 + l, layouts[l], traps));
      const GroundTruthSet one_pass = ReadCocoGroundTruthInOnePass(path);
      ASSERT_FALSE(one_pass.notes.empty());  // the annotations with id 0
      for (int threads : {1, 2, 4}) {
        SCOPED_TRACE("layout " + std::to_string(l) + (traps ? ", traps" : "") + ", threads " + std::to_string(threads));
        size_t parts = 0;
        bool in_parts = false;
        const GroundTruthSet read = ReadInParts(path, threads, &parts, &in_parts);
        EXPECT_GT(parts, 4u);  // cut: a member list, chunks, a member list
        // Without traps every cut falls between two annotations; with them,
        // a cut may fall inside one, and then the file is read in one pass.
        if (!traps) EXPECT_EQ(in_parts, l != 2);
        ExpectSameGroundTruth(read, one_pass);
      }
    }
  }
}

TEST(CocoGroundTruthParse, FilesItCannotCutReadInOnePass) {
  ScratchDir dir;
  // No whitespace after the commas: nowhere to cut.
  const std::string compact = dir.Write("compact.json", GtPartsText(300, 3, {{"images", "annotations"}, ","}));
  size_t parts = 0;
  ExpectSameGroundTruth(ReadInParts(compact, 2, &parts), ReadCocoGroundTruthInOnePass(compact));
  EXPECT_EQ(parts, 1u);
  // Small files are read in one pass.
  const std::string small = dir.Write("small.json", GtPartsText(3, 3, {{"images", "annotations"}}));
  ExpectSameGroundTruth(ReadInParts(small, 2, &parts), ReadCocoGroundTruthInOnePass(small));
  EXPECT_EQ(parts, 1u);
}

TEST(CocoGroundTruthParse, WrongGuessesReadAsOnePass) {
  ScratchDir dir;
  // An "annotations" member nested in an image before the root's.
  std::string nested = GtPartsText(300, 5, {{"images", "annotations"}});
  nested.replace(nested.find(R"("width": 640)"), 12, R"("annotations": [{"x": 1}, {"y": 2}], "width": 640)");
  // The root's "annotations" twice, and "images" on both sides of it.
  std::string repeated = GtPartsText(300, 5, {{"images", "annotations", "images"}});
  std::string twice = GtPartsText(300, 5, {{"images", "annotations", "categories", "annotations"}});
  for (const std::string& text : {nested, repeated, twice}) {
    const std::string path = dir.Write("guess.json", text);
    std::string one_pass_error, parts_error;
    GroundTruthSet one_pass, in_parts;
    try {
      one_pass = ReadCocoGroundTruthInOnePass(path);
    } catch (const InputError& e) {
      one_pass_error = e.what();
    }
    try {
      in_parts = ReadInParts(path, 2);
    } catch (const InputError& e) {
      parts_error = e.what();
    }
    EXPECT_EQ(parts_error, one_pass_error);
    if (one_pass_error.empty()) ExpectSameGroundTruth(in_parts, one_pass);
  }
}

TEST(CocoGroundTruthParse, EveryErrorIsTheOnePassError) {
  ScratchDir dir;
  const std::string good = GtPartsText(300, 9, {{"images", "annotations", "categories"}});
  // Faults in each part: the members before, a chunk, the members after,
  // and errors found when the set is put together.
  const std::vector<std::pair<std::string, std::string>> faults = {
      {R"("width": 640)", R"("width": -640)"},            // an image (before)
      {R"(], "iscrowd": 0}, {"id": 700,)", R"(, 1], "iscrowd": 0}, {"id": 700,)"},  // a box (a chunk)
      {R"({"id": 2, "name": "truck"})", R"({"id": 1, "name": "truck"})"},  // a category (after)
      {R"("image_id": 7,)", R"("image_id": 100000,)"},    // an image not listed
      {R"({"id": 299, "file_name")", R"({"id": 298, "file_name")"},  // a repeated image id
      {R"(, "category_id": 2, "bbox")", R"(, "category_id": 3, "bbox")"},  // an unknown category
      {R"(], "iscrowd": 1})", R"(], "iscrowd": 1} x)"},  // malformed JSON in a chunk
  };
  for (const auto& [find, replace] : faults) {
    SCOPED_TRACE(replace);
    std::string text = good;
    const size_t at = text.find(find, text.size() / 2 > find.size() && find[0] == ']' ? text.size() / 2 : 0);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, find.size(), replace);
    const std::string path = dir.Write("bad.json", text);
    std::string one_pass_error, parts_error;
    try {
      ReadCocoGroundTruthInOnePass(path);
    } catch (const InputError& e) {
      one_pass_error = e.what();
    }
    try {
      ReadInParts(path, 2);
    } catch (const InputError& e) {
      parts_error = e.what();
    }
    EXPECT_FALSE(one_pass_error.empty());
    EXPECT_EQ(parts_error, one_pass_error);
  }
}

}  // namespace
}  // namespace avdet
