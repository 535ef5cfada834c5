// Experiment manifests (io/manifest_reader.h): paths resolved against the
// manifest, and every error at its JSON path.
#include "avdet/io/manifest_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <utility>

#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet {
namespace {

TEST(Manifest, ErrorsNameTheField) {
  testing::ScratchDir dir;
  for (const auto& [text, where] : {std::pair{R"({"rows": []})", "ground_truth"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "group": "teacher"}]})", "rows[0].group"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": 3}]})", "rows[0].predictions"},
                                    {R"({"ground_truth": "x", "table": "big", "rows": []})", "table"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "baseline": "framediff"}]})",
                                     "rows[0].baseline"},  // no frames
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "baseline": "flow",
                                         "predictions": "p.json"}], "frames": {"frames": "f"}})",
                                     "rows[0]"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "preset": "p.json"}]})",
                                     "rows[0].preset"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "baseline": "bgsub",
                                         "camera_motion": 1}], "frames": {"frames": "f"}})",
                                     "rows[0].camera_motion"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "baseline": "bgsub",
                                         "camera_motion": "sideways"}], "frames": {"frames": "f"}})",
                                     "rows[0].camera_motion"},
                                    {R"({"ground_truth": "x", "rows": [], "frames": {"frames": "f", "video": "v"}})",
                                     "frames"},
                                    {R"({"ground_truth": "x", "rows": [], "frames": {"frames": "f", "fps": -3}})",
                                     "frames.fps"},
                                    // Seeds: repeated, unnamed, on a baseline row, without outputs, not integers.
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json", "seed": 1,
                                         "seeds": [{"seed": 2, "predictions": "q.json"}, {"seed": 1, "predictions": "r.json"}]}]})",
                                     "rows[0].seeds[1].seed: seed 1 is given twice"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json",
                                         "seeds": [{"seed": 2, "predictions": "q.json"}]}]})",
                                     "rows[0].seed"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "baseline": "flow", "seed": 1,
                                         "seeds": [{"seed": 2, "predictions": "q.json"}]}], "frames": {"frames": "f"}})",
                                     "rows[0].seeds"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json", "seed": 1,
                                         "seeds": [{"seed": 2}]}]})",
                                     "rows[0].seeds[0]: expected predictions or heatmaps"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json", "seed": -1}]})",
                                     "rows[0].seed"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json", "seed": 1.5}]})",
                                     "rows[0].seed"},
                                    {R"({"ground_truth": "x", "rows": [{"name": "a", "predictions": "p.json", "seed": 1,
                                         "seeds": [{"seed": 2, "predictions": "q.json", "epochs": 3}]}]})",
                                     "rows[0].seeds[0].epochs"}}) {
    try {
      ReadManifest(dir.Write("m.json", text));
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  }
}

TEST(Manifest, PathsAreRelativeToTheManifestAndMetricsAreChecked) {
  testing::ScratchDir dir;
  const std::string path = dir.Write("m.json", R"({"ground_truth": "gt.json", "splits": "/abs/splits.json",
      "columns": {"metrics": ["AP@0.25", "CD"]},
      "rows": [{"name": "a", "predictions": {"full": "p/a.json"}}, {"name": "b", "heatmaps": "h"}]})");
  const Manifest m = ReadManifest(path);
  EXPECT_EQ(m.ground_truth, (dir.path() / "gt.json").string());
  EXPECT_EQ(m.splits_file, "/abs/splits.json");
  EXPECT_EQ(m.rows[0].predictions.at("full"), (dir.path() / "p/a.json").string());
  EXPECT_EQ(m.rows[1].heatmaps, (dir.path() / "h").string());
  const Manifest b = ReadManifest(dir.Write("b.json", R"({"ground_truth": "gt.json",
      "rows": [{"name": "tuned", "baseline": "framediff", "preset": "fd.json", "camera_motion": true}],
      "frames": {"frames": "seq", "fps": 30}})"));
  EXPECT_EQ(b.rows[0].baseline, "framediff");
  EXPECT_EQ(b.rows[0].preset, (dir.path() / "fd.json").string());
  EXPECT_EQ(b.rows[0].camera_motion, "on");
  const Manifest c = ReadManifest(dir.Write("c.json", R"({"ground_truth": "gt.json",
      "rows": [{"name": "plain", "baseline": "flow", "camera_motion": "off"}, {"name": "default", "baseline": "flow"}],
      "frames": {"frames": "seq"}})"));
  EXPECT_EQ(c.rows[0].camera_motion, "off");
  EXPECT_EQ(c.rows[1].camera_motion, "") << "left out: the baseline's default, auto";
  EXPECT_EQ(b.frames.frames, (dir.path() / "seq").string());
  EXPECT_EQ(b.frames.fps, 30);
  EXPECT_EQ(m.metrics, (std::vector<std::string>{"AP@0.25", "CD"}));
  EXPECT_EQ(ManifestApThreshold("AP@0.25"), 0.25);
  EXPECT_FALSE(ManifestApThreshold("AP@0.1abc"));
  EXPECT_FALSE(ManifestApThreshold("AP@ 0.1"));
  EXPECT_FALSE(ManifestApThreshold("AP@1.5"));
  EXPECT_FALSE(ManifestApThreshold("groupCD"));
}

}  // namespace
}  // namespace avdet
