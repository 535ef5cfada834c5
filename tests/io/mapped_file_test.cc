// MappedFile: a file that shrinks while it is mapped is an InputError naming
// it, never a SIGBUS that ends the process (on any thread: ResultsParse
// reads its chunks on several).
#include "avdet/io/mapped_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <sstream>
#include <string>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::ScratchDir;

TEST(MappedFile, AFileThatShrinksWhileMappedReadsAsZerosAndIsReported) {
  const ScratchDir dir;
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  const std::string path = dir.Write("big.json", std::string(4 * page, 'x'));
  const MappedFile file(path);
  ASSERT_EQ(file.size(), 4 * page);
  EXPECT_EQ(file.data()[0], 'x');
  EXPECT_FALSE(file.Changed());
  file.CheckUnchanged();
  ASSERT_EQ(::truncate(path.c_str(), 100), 0);
  // Past the new end: zeros, not SIGBUS (which would end this test program).
  EXPECT_EQ(file.data()[2 * page + 5], '\0');
  EXPECT_EQ(file.data()[4 * page - 1], '\0');
  EXPECT_EQ(file.data()[50], 'x');  // before it, the file as it is
  EXPECT_TRUE(file.Changed());
  try {
    file.CheckUnchanged();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(std::string(e.what()), HasSubstr("the file shrank while it was read"));
    EXPECT_THAT(std::string(e.what()), HasSubstr(std::to_string(4 * page) + " bytes when opened, now 100"));
  }
  // Another mapping of the same path starts afresh.
  const MappedFile again(path);
  EXPECT_EQ(again.size(), 100u);
  EXPECT_FALSE(again.Changed());
}

// A results file truncated after it is mapped and cut into chunks, parsed on
// four threads: the reading reports the file, not a fault of its text.
TEST(MappedFile, AResultsFileTruncatedWhileItsChunksAreParsedIsAnInputError) {
  const ScratchDir dir;
  std::ostringstream gt_text;
  gt_text << R"({"images": [{"id": 1, "file_name": "a.jpg"}], "annotations": [], "categories": [{"id": 1, "name": "car"}]})";
  const std::string gt_path = dir.Write("gt.json", gt_text.str());
  std::ostringstream pred;
  pred << "[";
  for (int k = 0; k < 20000; ++k) {
    pred << (k ? ", " : "") << R"({"image_id": 1, "category_id": 1, "bbox": [1, 2, 3, 4], "score": 0.5})";
  }
  pred << "]";
  const std::string path = dir.Write("pred.json", pred.str());
  const GroundTruthSet gt = ReadCocoGroundTruth(gt_path);
  ResultsParse parse(path, 4096);
  ASSERT_GT(parse.NumChunks(), 100u);
  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(pred.str().size() / 3)), 0);
  ParallelFor(4, 4, [&](size_t) {
    while (parse.ParseNext()) {
    }
  });
  try {
    parse.Resolve(gt);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(std::string(e.what()), HasSubstr("the file shrank while it was read"));
  }
}

}  // namespace
}  // namespace avdet
