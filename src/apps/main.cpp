// The ddpnav command line: inspect worlds, run one episode, sweep benchmarks, write reports.
#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"ddpnav: Decremental Dynamics Planning for robot navigation"};
  app.set_version_flag("--version", DDPNAV_VERSION);
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
