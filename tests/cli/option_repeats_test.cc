// Nothing given twice (cli/option_repeats.h), over every option of every
// subcommand: the program's own CLI::App, built as main.cc builds it (the
// score command compiled in, the media and model commands from their
// modules beside the program). For the walks, the parse stops where the
// check runs (before any command's job), so that a repeat that got through
// is seen, not run.
#include <CLI/CLI.hpp>
#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "avdet/cli/commands.h"
#include "avdet/cli/option_repeats.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;

// Adds the commands of the module `file` (beside the program) through `entry`.
void AddFromModule(CLI::App& app, const std::string& file, const char* entry) {
  const std::filesystem::path path = std::filesystem::path(AVDET_BINARY).parent_path() / file;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(handle, nullptr) << dlerror();
  auto add = reinterpret_cast<void (*)(CLI::App*)>(dlsym(handle, entry));
  ASSERT_NE(add, nullptr) << entry;
  add(&app);
}

// The commands that run a job: subcommands without subcommands of their own.
void LeafCommands(CLI::App* app, std::vector<std::string> path,
                  std::vector<std::pair<std::vector<std::string>, CLI::App*>>* out) {
  const auto subs = app->get_subcommands([](CLI::App*) { return true; });
  if (subs.empty() && !path.empty()) out->push_back({path, app});
  for (CLI::App* sub : subs) {
    std::vector<std::string> longer = path;
    longer.push_back(sub->get_name());
    LeafCommands(sub, longer, out);
  }
}

// Thrown where the check has passed and the commands' jobs would run.
struct WouldRun {};

struct ProgramApp {
  CLI::App app{"avdet"};
  std::vector<std::pair<std::vector<std::string>, CLI::App*>> commands;
  int ran = 0;  // command lines that got past the check

  // `stop`: no job runs once the check has passed.
  explicit ProgramApp(bool stop) {
    app.require_subcommand(1);
    cli::AddScoreCommand(app);
    AddFromModule(app, "libavdet_media_commands.so", "avdet_add_media_commands");
    if (AVDET_WITH_MODELS) AddFromModule(app, "libavdet_model_commands.so", "avdet_add_model_commands");
    if (stop) {
      cli::RefuseRepeats(app, [this] {
        ++ran;
        throw WouldRun{};
      });
    } else {
      cli::RefuseRepeats(app);
    }
    LeafCommands(&app, {}, &commands);
  }

  // Parses `args` (after "avdet"); the error's message, "" when none.
  std::string Parse(std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());
    try {
      app.parse(args);
    } catch (const std::exception& e) {  // CLI::Error, or the repeat's std::invalid_argument
      return e.what();
    } catch (const WouldRun&) {
      return "";
    }
    return "";
  }
};

TEST(OptionRepeats, EveryOneValueOptionAndFlagOfEveryCommandRefusesASecond) {
  ProgramApp p(/*stop=*/true);
  ASSERT_GE(p.commands.size(), AVDET_WITH_MODELS ? 14u : 10u);
  size_t checked = 0, by_the_program = 0;
  for (const auto& [path, cmd] : p.commands) {
    for (const CLI::Option* option : cmd->get_options()) {
      if (option->get_positional() || option == cmd->get_help_ptr() || option == cmd->get_help_all_ptr()) continue;
      if (!cli::TakesOneValue(*option)) continue;
      const std::string name = option->get_name(false, false);
      std::vector<std::string> args = path;
      const bool flag = option->get_expected_max() == 0;
      for (int twice = 0; twice < 2; ++twice) {
        args.push_back(name);
        if (!flag) args.push_back("1");
      }
      // The command's other requirements (a missing --out, a value its
      // validator refuses) may stop the parse first; then the check itself
      // says what the command line holds.
      const std::string message = p.Parse(args);
      if (message.find("is given twice") != std::string::npos) {
        EXPECT_THAT(message, HasSubstr(name + " is given twice")) << ::testing::PrintToString(args);
        ++by_the_program;
      }
      EXPECT_THAT(cli::FirstRepeat(p.app), HasSubstr(name + " is given twice")) << ::testing::PrintToString(args);
      ++checked;
    }
  }
  EXPECT_GE(checked, AVDET_WITH_MODELS ? 150u : 100u);  // without the models module: no train, predict
  EXPECT_GE(by_the_program, 15u);  // the commands without other requirements: refused by the program's own check
  EXPECT_EQ(p.ran, 0);
}

TEST(OptionRepeats, EveryListOptionOfEveryCommandRefusesARepeatedEntry) {
  ProgramApp p(/*stop=*/true);
  size_t checked = 0;
  for (const auto& [path, cmd] : p.commands) {
    for (const CLI::Option* option : cmd->get_options()) {
      if (option->get_positional() || cli::TakesOneValue(*option)) continue;
      const std::string name = option->get_name(false, false);
      const bool keyed = option->get_type_name().find('=') != std::string::npos;
      std::vector<std::string> args = path;
      // "1" twice; a NAME=VALUE option: one name with two values.
      for (const char* value : {"1=a", "1=b"}) {
        args.push_back(name);
        args.push_back(keyed ? value : "1");
      }
      p.Parse(args);
      EXPECT_THAT(cli::FirstRepeat(p.app), HasSubstr("\"1\" is given twice")) << ::testing::PrintToString(args);
      ++checked;
    }
  }
  EXPECT_GE(checked, 15u);
  EXPECT_EQ(p.ran, 0);
}

TEST(OptionRepeats, ARepeatStopsTheCommandLineBeforeItsJob) {
  ProgramApp p(/*stop=*/true);
  // Complete command lines but for the repeat: refused.
  EXPECT_THAT(p.Parse({"noise", "in.wav", "out.wav", "--snr", "20", "--snr", "30"}), HasSubstr("--snr is given twice"));
  EXPECT_THAT(p.Parse({"noise", "in.wav", "out.wav", "--snr", "20", "--seed", "1", "--seed", "1"}),
              HasSubstr("--seed is given twice"));
  EXPECT_THAT(p.Parse({"heuristic", "--out", "o", "--channels", "0,00,1"}), HasSubstr("\"00\" is given twice (as \"0\")"));
  EXPECT_THAT(p.Parse({"baseline", "framediff", "--frames", "f", "--out", "o.json", "--set", "close=3", "--set",
                       "close=5"}),
              HasSubstr("--set: \"close\" is given twice"));
  EXPECT_THAT(p.Parse({"snr-sweep", "--out", "o", "--predictions", "20=a.json", "--predictions", "20.0=b.json"}),
              HasSubstr("--predictions: \"20.0\" is given twice"));
  EXPECT_THAT(p.Parse({"synth", "--out", "o", "--quiet", "--quiet"}), HasSubstr("--quiet is given twice"));
  EXPECT_EQ(p.ran, 0);
  // Once each: past the check.
  EXPECT_EQ(p.Parse({"noise", "in.wav", "out.wav", "--snr", "20", "--seed", "1"}), "");
  EXPECT_EQ(p.ran, 1);
}

TEST(OptionRepeats, TheProgramsCheckRunsBeforeTheJob) {
  ProgramApp p(/*stop=*/false);  // as main.cc: the job runs when nothing is repeated
  const testing::ScratchDir dir;
  const std::string missing = (dir.path() / "missing.wav").string(), out = (dir.path() / "out.wav").string();
  EXPECT_THAT(p.Parse({"noise", missing, out, "--snr", "20", "--seed", "1", "--seed", "1"}),
              HasSubstr("--seed is given twice"));
  // Once each: the job runs, and stops at its missing input.
  EXPECT_THAT(p.Parse({"noise", missing, out, "--snr", "20", "--seed", "1"}), HasSubstr("missing.wav"));
}

}  // namespace
}  // namespace avdet
