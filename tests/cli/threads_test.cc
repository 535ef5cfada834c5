// OpenMP's threads are the program's --threads, whatever the environment
// says (cli/main.cc drops OMP_NUM_THREADS and OMP_THREAD_LIMIT before
// libtorch is loaded; the model jobs set libtorch's count from --threads
// before they load anything).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::Quote;

TEST(ProgramThreads, TheModelCommandsUseThreadsWhateverOpenMpsEnvironmentSays) {
  if (!AVDET_WITH_MODELS) GTEST_SKIP() << "the reference models (libtorch) are not built";
  const testing::ScratchDir dir;
  const std::string d = (dir.path() / "d").string(), model = (dir.path() / "m.pt").string();
  std::string text;
  ASSERT_EQ(testing::RunAvdet("synth --out " + Quote(d) + " --scenes 1 --dynamic 0 --minutes 0.1 --seed 3 --quiet "
                              "--spectrograms",
                              &text),
            0)
      << text;
  // 100000 threads asked of OpenMP (its first parallel region would try to
  // start them, and abort when it cannot); a limit of one would cap --threads.
  const std::string env = "OMP_NUM_THREADS=100000 OMP_THREAD_LIMIT=1 ";
  ASSERT_EQ(testing::RunCommand(env + Quote(AVDET_BINARY) + " train teacher --dataset " + Quote(d) + " --out " +
                                    Quote(model) + " --epochs 1 --threads 1 --quiet",
                                &text),
            0)
      << text;
  for (const char* threads : {"1", "2"}) {
    const std::string out = (dir.path() / (std::string("h") + threads)).string();
    ASSERT_EQ(testing::RunCommand(env + Quote(AVDET_BINARY) + " predict teacher --model " + Quote(model) +
                                      " --dataset " + Quote(d) + " --out " + Quote(out) + " --threads " + threads,
                                  &text),
              0)
        << text;
    EXPECT_THAT(text, HasSubstr("wrote 3 heatmaps"));
  }
}

}  // namespace
}  // namespace avdet
