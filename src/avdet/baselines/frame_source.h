// Frames in for the baselines: the pairs (previous frame, frame) whose
// moving vehicles a baseline boxes, and the key each output carries.
//
// Sources:
//   - a plain image directory: the images (IsFrameImage) in natural order,
//     by the last run of digits in their names (img2 before img10, whatever
//     the zero padding); each image's key is its file stem; every image but
//     the first is paired with one before it. The order must be one: an
//     InputError names the file when some names have a number and others
//     none (a directory where no name has one is ordered by name), when two
//     share a number or a stem, or when a number has more than 18 digits;
//     a directory of fewer than two frames (one, with `with_first`) is an
//     InputError naming it (and its one frame);
//   - a video file through OpenCV's VideoCapture: keys are frame numbers
//     from 0; every frame but the first is paired with the one before;
//   - a dataset in the published layout: each test image
//     test/<scene>/img_<n>_<t>.jpg is paired with its predecessor in the full
//     sequence train/<scene>/eval/cam0_rectified: the frame of the largest
//     number below n (normally n - 1). Keys are "<scene>/img_<n>_<t>", the
//     key the VOC test annotations have. A test image without an earlier
//     frame (the first of its recording) gets no boxes and is listed in
//     `skipped`.
// Without `with_first` the first frame of a directory or video has no
// partner either: it is listed in `skipped` (no boxes by construction).
// `only` restricts the output to the given keys. With `with_first` (for
// baselines that look at one frame, such as the detector) the first frame
// is planned too, with an empty previous_ref, and nothing is skipped.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet::baselines {

struct FramePair {
  std::string key;           // the output key of the second frame
  std::string previous_ref;  // path, or "#<frame number>" in a video
  std::string current_ref;
  std::string scene;         // "" outside the dataset layout
  // Dataset layout: the frames of the full sequence after the scene's
  // previous planned image and before this one, in order, previous_ref
  // among them (what a baseline with a model of the sequence, bgsub,
  // learns from between scored images); empty elsewhere, where every
  // frame is planned.
  std::vector<std::string> between_refs;
};

struct FramePlan {
  std::vector<FramePair> pairs;
  std::string video;                 // non-empty: refs are frame numbers of this video
  std::vector<std::string> skipped;  // keys of frames without an earlier frame (not planned): no boxes
};

// `gap` frames back (directory, video); dataset: `gap_frames` frames back
// when > 0, else `gap_s` seconds back by the names' timestamps (0 or no
// timestamps: the predecessor).
FramePlan PlanDirectory(const std::string& dir, const std::set<std::string>& only = {}, bool with_first = false,
                        int gap = 1);
FramePlan PlanVideo(const std::string& path, const std::set<std::string>& only = {}, bool with_first = false,
                    int gap = 1);
FramePlan PlanDataset(const std::string& dataset_dir, const std::set<std::string>& only = {},
                      bool with_first = false, double gap_s = 0, int gap_frames = 0);


// Where a command's frames come from: exactly one of the three sources,
// and optionally only some keys.
struct FrameSource {
  std::string dataset;            // a dataset in the published layout (PlanDataset)
  std::string frames;             // a directory of frames (PlanDirectory)
  std::string video;              // a video file (PlanVideo)
  std::vector<std::string> only;  // only these keys; empty: every frame
  // How far back each frame's partner lies, so that motion between the two
  // is alike at any frame rate: `gap_s` seconds at the source's rate (a
  // video's own, `fps` for a directory, the timestamps of the dataset
  // layout), the latest frame at least that far back (the earliest frame
  // when none is), never less than one frame; or, when `gap_frames` > 0,
  // that many frames. A directory without `fps` pairs consecutive frames.
  double gap_s = 0.1;  // seconds, [0, 3600]; 0: the previous frame
  int gap_frames = 0;  // frames, [0, 1000000]; 0: from gap_s
  double fps = 0;      // frames per second of a directory, 0 (unknown) or (0, 1e6]

  bool IsValid(std::string* error) const;  // exactly one source, the gap's ranges
};

// The gap in frames of `source` at `fps` frames per second (0: unknown).
int GapFrames(const FrameSource& source, double fps);

// The plan of `source`; `with_first` as above. A key in `only` that names
// no frame of the source is an std::invalid_argument that shows a key.
FramePlan PlanFrames(const FrameSource& source, bool with_first);

// The most pixels a frame may have (its JPEG or PNG header is checked
// before it is decoded).
inline constexpr int64_t kMaxFramePixels = kMaxImagePixels;  // core/dataset.h

// The most frames a video may have (its container's count is checked before
// the plan holds a pair per frame): 37 hours at 30 frames per second. A
// count above the file's size in bytes is refused too (no frame takes less
// than a byte), so that a header claiming 2^31 frames stops at once.
inline constexpr long long kMaxVideoFrames = 4000000;

// Opens the video at `path` for reading, without a line on stderr from
// OpenCV or its backends (FFmpeg preferred, where OpenCV has it: GStreamer
// prints its own warnings for a file it cannot read); throws InputError
// when the file is missing or cannot be opened, or its frames are larger
// than kMaxFramePixels.
cv::VideoCapture OpenVideo(const std::string& path);

// Reads an image as 8-bit BGR; throws InputError naming the file when it is
// missing, unreadable or larger than kMaxFramePixels.
cv::Mat ReadFrame(const std::string& path);

}  // namespace avdet::baselines
