// ResultsParse: a results file parsed in chunks, on any number of threads,
// reads exactly as the same file in one piece: the same predictions in the
// same order, and the same first error, wherever the cuts fall.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/categories.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

using testing::ScratchDir;

constexpr size_t kSmallChunks = 4096;      // the smallest chunk ResultsParse cuts
constexpr size_t kOnePiece = size_t{1} << 40;  // no cut at all

// 40 images with ids 1..40 and keys "s/img_<id>", two categories.
std::string GroundTruthText() {
  std::ostringstream out;
  out << R"({"images": [)";
  for (int i = 1; i <= 40; ++i) out << (i > 1 ? ", " : "") << R"({"id": )" << i << R"(, "file_name": "s/img_)" << i << R"(.jpg"})";
  out << R"(], "annotations": [{"image_id": 1, "category_id": 1, "bbox": [0, 0, 5, 5]}],
            "categories": [{"id": 1, "name": "car"}, {"id": 2, "name": "truck"}]})";
  return out.str();
}

// `n` predictions with every form an element takes: integer ids, string
// keys, Ultralytics file names, categories, members a reader skips (strings
// holding "}, {" and "][", nested arrays of objects) and three separators.
std::string ResultsText(int n, uint32_t seed, bool traps) {
  std::mt19937 rng(seed);
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      const int s = static_cast<int>(rng() % 3);
      out << (s == 0 ? ", " : s == 1 ? ",\n  " : ",");
    }
    const int image = 1 + static_cast<int>(rng() % 40);
    out << "{";
    switch (rng() % 3) {
      case 0: out << R"("image_id": )" << image; break;
      case 1: out << R"("image_id": "s/img_)" << image << R"(")"; break;
      default: out << R"("image_id": 999, "file_name": "img_)" << image << R"(.jpg")"; break;
    }
    out << R"(, "category_id": )" << 1 + rng() % 2 << R"(, "bbox": [)" << (rng() % 1000) / 7.0 << ", "
        << (rng() % 1000) / 3.0 << ", " << 1 + rng() % 50 << ", " << 1 + rng() % 50 << R"(], "score": )"
        << (rng() % 100000) / 100000.0;
    if (traps && rng() % 5 == 0) out << R"(, "note": "a}, {b ][ c")";
    if (traps && rng() % 7 == 0) out << R"(, "extra": [{"a": 1}, {"b": [2, {"c": 3}]}])";
    out << "}";
  }
  out << "]\n";
  return out.str();
}

// Every box of every image with its file position, as text to compare.
std::string Describe(const PredictionSet& p) {
  std::ostringstream out;
  out.precision(17);
  out << p.num_read << " read, " << p.num_dropped_unknown << " dropped, classes";
  for (const std::string& name : p.class_names) out << " " << name;
  out << "\n";
  for (size_t i = 0; i < p.NumImages(); ++i) {
    for (size_t k = 0; k < p.BoxesOf(i).size(); ++k) {
      const Detection& d = p.BoxesOf(i)[k];
      out << i << " " << p.FileOrderOf(i)[k] << " " << d.box.x << " " << d.box.y << " " << d.box.w << " " << d.box.h
          << " " << d.score << " " << d.label << "\n";
    }
  }
  return out.str();
}

// Parses `path` in chunks of `chunk_bytes` on `threads` threads.
PredictionSet Parse(const std::string& path, const GroundTruthSet& gt, size_t chunk_bytes, int threads,
                    const ResultsReadOptions& options = {}, size_t* chunks = nullptr) {
  ResultsParse parse(path, chunk_bytes);
  if (chunks) *chunks = parse.NumChunks();
  ParallelFor(static_cast<size_t>(threads), threads, [&](size_t) {
    while (parse.ParseNext()) {
    }
  });
  return parse.Resolve(gt, options);
}

// The error a parse throws, as "file | where | message"; "none" if none.
std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.file() + " | " + e.where() + " | " + e.what();
  }
  return "none";
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ResultsParseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_ = ReadCocoGroundTruth(dir_.Write("gt.json", GroundTruthText()));
    names_ = GroundTruthCategories(gt_);
  }

  ScratchDir dir_;
  GroundTruthSet gt_;
  CategoryNames names_;
};

TEST_F(ResultsParseTest, ChunksOnAnyThreadsReadAsOnePiece) {
  for (const bool traps : {false, true}) {
    for (const uint32_t seed : {1u, 2u, 3u}) {
      const std::string path = dir_.Write("pred.json", ResultsText(900, seed, traps));
      const std::string bytes = Slurp(path);
      const ResultsReadOptions options{false, &names_};
      size_t one = 0, many = 0;
      const std::string whole = Describe(Parse(path, gt_, kOnePiece, 1, options, &one));
      EXPECT_EQ(one, 1u);
      for (const int threads : {1, 2, 3}) {
        EXPECT_EQ(Describe(Parse(path, gt_, kSmallChunks, threads, options, &many)), whole)
            << "seed " << seed << (traps ? " with traps" : "") << ", " << threads << " thread(s)";
        EXPECT_GT(many, 10u);  // the file was cut
      }
      // The file itself is never written.
      EXPECT_EQ(Slurp(path), bytes);
    }
  }
}

TEST_F(ResultsParseTest, ReadCocoResultsIsTheParseInOnePass) {
  const std::string path = dir_.Write("pred.json", ResultsText(300, 9, true));
  const ResultsReadOptions options{false, &names_};
  EXPECT_EQ(Describe(ReadCocoResults(path, gt_, options)), Describe(Parse(path, gt_, kSmallChunks, 2, options)));
}

TEST_F(ResultsParseTest, EveryFaultIsTheOnePieceError) {
  const std::string good = ResultsText(900, 5, false);
  // The text of element k: from its '{' (elements here hold no nested
  // object) to its '}'.
  auto element_start = [](const std::string& t, int k) {
    size_t at = 0;
    for (int seen = -1; seen < k; ++seen) at = t.find('{', at + 1);
    return at;
  };
  auto replace_element = [&](std::string t, int k, const std::string& with) {
    const size_t begin = element_start(t, k);
    return t.replace(begin, t.find('}', begin) + 1 - begin, with);
  };
  auto break_syntax = [&](std::string t, int k) { return t.insert(element_start(t, k) + 1, "\"x\" 1, "); };
  const std::string unknown_image = R"({"image_id": 77777, "bbox": [0, 0, 1, 1], "score": 0.5})";
  struct Fault {
    const char* what;
    std::string text;
  };
  const std::vector<Fault> faults = {
      {"a syntax error late", break_syntax(good, 700)},
      {"a wrong type", replace_element(good, 450, R"({"image_id": 3, "bbox": [0, 0, 1, 1], "score": "high"})")},
      {"a missing bbox", replace_element(good, 600, R"({"image_id": 3, "box": [0, 0, 1, 1], "score": 0.5})")},
      {"an unknown image, then a syntax error", replace_element(break_syntax(good, 700), 100, unknown_image)},
      {"a syntax error, then an unknown image", break_syntax(replace_element(good, 800, unknown_image), 200)},
      {"an unknown category",
       replace_element(good, 333, R"({"image_id": 3, "category_id": 9, "bbox": [0, 0, 1, 1], "score": 0.5})")},
      {"text after the array", good + "{}"},
      {"a truncated file", good.substr(0, good.size() / 2)},
      {"a NUL byte", good.substr(0, good.size() * 3 / 4) + std::string(1, '\0') + good.substr(good.size() * 3 / 4 + 1)},
      {"an object at the top level", "{\"a\": " + good + "}"},
  };
  for (const Fault& fault : faults) {
    const std::string path = dir_.Write("bad.json", fault.text);
    const ResultsReadOptions options{false, &names_};
    const std::string whole = ErrorOf([&] { Parse(path, gt_, kOnePiece, 1, options); });
    EXPECT_NE(whole, "none") << fault.what;
    for (const int threads : {1, 2}) {
      EXPECT_EQ(ErrorOf([&] { Parse(path, gt_, kSmallChunks, threads, options); }), whole)
          << fault.what << ", " << threads << " thread(s)";
    }
  }
  // The element faults name their element.
  const std::string late = dir_.Write("late.json", faults[0].text);
  EXPECT_THAT(ErrorOf([&] { Parse(late, gt_, kSmallChunks, 2, {false, &names_}); }), ::testing::HasSubstr("line"));
  const std::string typed = dir_.Write("typed.json", faults[1].text);
  EXPECT_THAT(ErrorOf([&] { Parse(typed, gt_, kSmallChunks, 2, {false, &names_}); }),
              ::testing::HasSubstr("[450].score"));
  const std::string first = dir_.Write("first.json", faults[3].text);
  EXPECT_THAT(ErrorOf([&] { Parse(first, gt_, kSmallChunks, 2, {false, &names_}); }),
              ::testing::HasSubstr("[100].image_id"));
}

TEST_F(ResultsParseTest, DroppedImagesKeepTheirFilePositions) {
  std::string text = ResultsText(900, 4, false);
  for (size_t at = text.find("\"image_id\": 3"); at != std::string::npos; at = text.find("\"image_id\": 3", at + 1)) {
    text.replace(at, 13, "\"image_id\": 5000");  // ids 3 and 30-39: not in the ground truth
  }
  const std::string path = dir_.Write("pred.json", text);
  const ResultsReadOptions options{true, &names_};
  const PredictionSet whole = Parse(path, gt_, kOnePiece, 1, options);
  EXPECT_GT(whole.num_dropped_unknown, 0u);
  EXPECT_EQ(Describe(Parse(path, gt_, kSmallChunks, 2, options)), Describe(whole));
}

}  // namespace
}  // namespace avdet
