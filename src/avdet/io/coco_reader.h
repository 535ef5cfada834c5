// COCO ground truth and COCO results (predictions) JSON.
//
// Ground truth (ReadCocoGroundTruth): an object with
//   images:      [{id: int, file_name?: str, width?: int, height?: int}]
//   annotations: [{image_id: int, bbox: [x, y, w, h], iscrowd?: 0|1,
//                  category_id?: int, area?: number, id?: int, ...}]
//   categories?: [{id: int, name: str}]
// Image ids must be unique. An image's key is its file_name without
// extension (its id as text when file_name is absent). iscrowd boxes are
// ignored crowd regions. Every annotation is kept, labelled with its
// category: GroundTruthSet::class_names holds the category names in the
// order of "categories" (ids as text when the file has no categories), and
// an annotation whose category_id is not listed there is an error; one
// without category_id has no label. `area` is kept for COCO's area ranges.
// An annotation id of 0 adds a note (pycocotools never matches such a box).
// Boxes need finite numbers within +-1e9 pixels (kMaxCoordinate) and
// w, h >= 0; image width and height are whole pixels from 0 to 1,000,000.
// Images come out sorted by id.
//
// Results (ReadCocoResults): an array of
//   {image_id: int | str, bbox: [x, y, w, h], score: number,
//    category_id?: int, file_name?: str}
// The image is found by the rules of image_keys.h (id, key, stem, numeric
// stem, Ultralytics' file_name member). A prediction's category_id is named
// through `categories` (categories.h); an id the source does not know is an
// error that lists the ids it knows. Without `categories`, or without a
// category_id, a prediction has no label. A prediction for an image the
// ground truth does not hold is an error, or, with drop_unknown_images,
// dropped and counted.
#pragma once

#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/io/categories.h"

namespace avdet {

class MappedFile;  // io/mapped_file.h

// Reads in parts (CocoGroundTruthParse below) on the calling thread.
GroundTruthSet ReadCocoGroundTruth(const std::string& path);
// The reference reading: the whole text in one pass, with a parser whose
// index (four bytes per byte of the file) lives as long as the reading.
// Every reading in parts gives its set and its errors.
GroundTruthSet ReadCocoGroundTruthInOnePass(const std::string& path);

// The same in parts, on any number of threads:
//
//   CocoGroundTruthParse parse(path);  // maps the file, finds its parts
//   while (parse.ParseNext()) {}       // on any number of threads
//   GroundTruthSet gt = parse.Take();  // the set, or the reading's error
//
// The first `"annotations": [` of the text is taken for the root's member,
// its array cut into chunks as a results file is (ResultsParse below), the
// last chunk ending at the "]" that closes it; the members before it are
// read as an object closed by a "}" written over the comma before the
// member, those after it as an object opened by a "{" written over the
// comma after the array (in the program's copy of the pages; the file is
// never written). Each part is parsed on its own; the thread that finishes
// the last one puts the set together. A guess that is wrong (the key
// nested or inside a string, a cut that is not between two annotations,
// a member repeated on both sides) leaves a part that does not parse or
// is refused, and then the file is read in one pass
// (ReadCocoGroundTruthInOnePass): the set and every error are the one
// pass's. The chunks reuse the thread's parser, whose index holds a chunk,
// not the file. A file under two
// chunks, or without a cut, is read in one pass.
class CocoGroundTruthParse {
 public:
  static constexpr size_t kChunkBytes = size_t{1} << 20;
  static constexpr size_t kMinChunkBytes = 64;  // smaller chunk_bytes are read as this (tests, fuzzing)
  // Throws InputError when the file cannot be opened.
  explicit CocoGroundTruthParse(std::string path, size_t chunk_bytes = kChunkBytes);
  ~CocoGroundTruthParse();
  CocoGroundTruthParse(const CocoGroundTruthParse&) = delete;
  CocoGroundTruthParse& operator=(const CocoGroundTruthParse&) = delete;

  // Parts the reading has (1 when it reads in one pass).
  size_t NumParts() const { return pieces_.size(); }
  // Parses the next part no thread has taken; false when none is left.
  // Safe on several threads at once; never throws (an error is kept).
  bool ParseNext();
  // Parses what is left, then returns the set or throws its error; call it
  // once no other thread is inside ParseNext.
  GroundTruthSet Take();
  // True once the last part is parsed and the set put together (or its
  // error kept).
  bool Assembled() const { return assembled_.load(std::memory_order_acquire); }
  // Once assembled: true when the parts were put together, false when the
  // file was read in one pass (not cut, or a guess that proved wrong).
  bool ReadInParts() const { return split_; }

  struct Piece;  // one part as parsed (coco_ground_truth.cc)

 private:
  bool Split(size_t chunk_bytes);
  void Run(Piece* piece);
  void Assemble();

  std::string path_;
  std::unique_ptr<MappedFile> file_;
  std::vector<std::unique_ptr<Piece>> pieces_;
  std::vector<std::pair<size_t, char>> overwritten_;  // the changed bytes as in the file
  bool split_ = false;
  size_t max_chunk_ = 0;  // bytes of the longest chunk
  std::atomic<size_t> next_{0}, done_{0};
  std::atomic<bool> assembled_{false};
  std::optional<GroundTruthSet> result_;
  std::exception_ptr error_;
};

struct ResultsReadOptions {
  // Drop predictions whose image is not in the ground truth (counted in
  // PredictionSet::num_dropped_unknown) instead of failing.
  bool drop_unknown_images = false;
  // Names of category ids; nullptr: predictions carry no label.
  const CategoryNames* categories = nullptr;
};

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options = {});

// The same in two steps, so that the parse (the most of it) needs no ground
// truth and runs on several threads, beside the ground truth's reading:
//
//   ResultsParse parse(path);            // maps the file, finds its chunks
//   while (parse.ParseNext()) {}         // on any number of threads
//   PredictionSet p = parse.Resolve(gt); // image keys and category ids
//
// The top-level array is cut into chunks of about `chunk_bytes` between
// two elements where a separator with whitespace ("}, {", as Python's json
// writes) lets each be parsed as an array of its own; each chunk is parsed
// on its own. The chunks' elements, in order, are the file's: a cut that
// falls anywhere but between two elements of the top-level array leaves a
// chunk that does not parse, and then (as for any fault) the file is parsed
// again whole, in one piece, so that every error names the same element,
// path and message, in the same order, as a reading in one pass would:
// a fault's element comes after the image and category errors of the
// elements before it. Figures never depend on the chunks or the threads.
struct ParsedPrediction;  // coco_reader.cc
class ResultsParse {
 public:
  static constexpr size_t kChunkBytes = size_t{1} << 20;
  // Throws InputError when the file cannot be opened.
  explicit ResultsParse(std::string path, size_t chunk_bytes = kChunkBytes);
  ~ResultsParse();
  ResultsParse(const ResultsParse&) = delete;
  ResultsParse& operator=(const ResultsParse&) = delete;

  size_t NumChunks() const { return chunks_.size(); }
  // Parses the next chunk no thread has taken; false when none is left.
  // Safe on several threads at once; never throws (a fault is kept).
  bool ParseNext();
  // After every chunk is parsed: finds each prediction's image and class
  // (throws InputError for a fault of the file, as ReadCocoResults).
  PredictionSet Resolve(const GroundTruthSet& gt, const ResultsReadOptions& options = {});

  struct Chunk;  // one chunk's elements as parsed (coco_reader.cc)

 private:
  void ParseChunk(Chunk* chunk);

  std::string path_;
  std::unique_ptr<MappedFile> file_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  std::vector<std::pair<size_t, char>> overwritten_;  // the cuts' bytes as in the file
  size_t max_chunk_ = 0;  // bytes of the longest chunk
  std::atomic<size_t> next_{0};
};

}  // namespace avdet
