#include <iostream>

#include "apps/commands.hpp"
#include "bench/calibration_report.hpp"

namespace ddpnav {

void add_calibrate_options(CLI::App& command, CalibrateCliOptions& options) {
  command.add_option("--out", options.out_dir, "output directory: gazebo.yaml, calibration.md, plots/")->required();
  command.add_option("--reference", options.reference, "the profile to fit to")->default_val("ode");
  command.add_option("--start", options.start, "the fast-plant profile the fit starts from")->default_val("gazebo");
  command.add_option("--seed", options.seed, "seed of the random command sequences")->default_val(1);
}

int command_calibrate(const GlobalOptions& global, const CalibrateCliOptions& cli) {
  const ConfigStore store = make_config_store(global);
  CalibrateOptions options;
  options.out_dir = cli.out_dir;
  options.reference_profile = cli.reference;
  options.start_profile = cli.start;
  options.seed = cli.seed;
  run_calibration(store, options, std::cerr);
  return 0;
}

}  // namespace ddpnav
