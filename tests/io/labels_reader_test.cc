// labels.txt: runs of images with a moving vehicle (io/labels_reader.h).
#include "avdet/io/labels_reader.h"

#include <gtest/gtest.h>

#include <utility>

#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet {
namespace {

TEST(Labels, RunsAndErrors) {
  testing::ScratchDir dir;
  const std::string ok = dir.Write("labels.txt", "# runs\n0 1\n\n3 3\n");
  EXPECT_EQ(ReadLabels(ok, 5), (std::vector<bool>{true, true, false, true, false}));
  EXPECT_EQ(ReadLabels(dir.Write("one.txt", "1 2\n"), 3, 1), (std::vector<bool>{true, true, false}));
  for (const auto& [text, what] : {std::pair{"0 1\n2\n", "line 2"}, {"0 x\n", "line 1"}, {"3 2\n", "after end"},
                                   {"0 9\n", "outside"}, {"1 2 3\n", "line 1"}}) {
    try {
      ReadLabels(dir.Write("bad.txt", text), 5);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.txt"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace avdet
