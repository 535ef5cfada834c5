// avdet: evaluate and benchmark moving-vehicle detectors.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "avdet/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"avdet: evaluate and benchmark moving-vehicle detectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "avdet 0.1.0");
  // The closed table of subcommands.
  avdet::cli::AddScoreCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "avdet: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
