// `ddpnav calibrate`: fit the fast plant to the ODE Jackal and write the fitted profile (YAML), a
// Markdown report (parameters, RMS error per sequence kind for the fitted, starting and ideal
// plants) and SVG plots of ODE against fast against ideal for a few sequences.
#pragma once

#include <ostream>
#include <string>

#include "config/config.hpp"
#include "sim/calibration.hpp"

namespace ddpnav {

struct CalibrateOptions {
  std::string out_dir;                 // written: gazebo.yaml, calibration.md, plots/*.svg
  std::string reference_profile = "ode";  // the plant to fit to
  std::string start_profile = "gazebo";   // where the fit starts; its non-fitted keys are kept
  std::uint64_t seed = 1;              // random command sequences
};

/// The profile text for `fitted` (all keys of a fast profile, fitted values marked as such).
std::string fast_profile_yaml(const PlantConfig& fitted, const std::string& header_comment);

/// Runs the calibration and writes its outputs; a summary line goes to `log`. Throws ConfigError for
/// unusable profiles, std::runtime_error when a file cannot be written.
void run_calibration(const ConfigStore& store, const CalibrateOptions& options, std::ostream& log);

}  // namespace ddpnav
