// System identification of the fast plant against a reference plant (the ODE Jackal): both are
// driven by the same 20 Hz command sequences, and the fast plant's parameters are fitted by
// Levenberg-Marquardt least squares on pose and velocity errors over 0.5 to 2 s horizons.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "msgs/messages.hpp"
#include "sim/plant.hpp"

namespace ddpnav {

/// One test drive: a command per control period.
struct CommandSequence {
  std::string name;   // e.g. "step-v-1.5"
  std::string kind;   // step, ramp, chirp, random (fit); drive (validation)
  std::vector<VelocityCommand> commands;
};

/// Steps, ramps, chirps and random sequences in v and w up to 2 m/s and 4 rad/s, turning on the
/// spot and at speed. Deterministic in `seed`.
std::vector<CommandSequence> calibration_sequences(double control_rate, std::uint64_t seed);

/// Held out of the fit, to check it where episodes need it: "drive" sequences as a navigating
/// planner commands (cruise at 1-2 m/s turning every cycle within 3 m/s^2 of lateral acceleration,
/// hard stops while turning, restarts). Deterministic in `seed`.
std::vector<CommandSequence> validation_sequences(double control_rate, std::uint64_t seed);

/// The true states at every control tick: states[k] just before command k (size commands + 1).
struct RecordedRun {
  std::vector<PlantState> states;
};
RecordedRun record_run(PlantModel& plant, const CommandSequence& sequence, double control_rate, double physics_rate);

struct CalibrationOptions {
  double control_rate = 20.0;
  double physics_rate = 200.0;
  double window = 2.0;            // s: each window starts the fast plant from the reference state
  double window_stride = 0.5;     // s between window starts
  std::vector<double> horizons{0.5, 1.0, 1.5, 2.0};  // s into a window where errors count
  double yaw_scale = 0.5;         // m per rad: a heading error weighs as this much position error
  double velocity_scale = 0.25;   // s: a velocity error weighs as this much position error per m/s
  int max_iterations = 60;        // Levenberg-Marquardt iterations
};

/// A fast-plant parameter the fit may move, with its allowed range (plant.yaml's ranges).
struct FitParameter {
  std::string key;  // profile key, e.g. "slip.yaw_rate_efficiency"
  double PlantConfig::*field;
  double min, max;
};
/// The dynamics parameters of `start`'s model: with skid dynamics on (skid_friction > 0) the lag,
/// friction, slip velocity, yaw inertia and contact geometry; otherwise the lag, yaw efficiency at
/// rest and its change with speed, kinematic and friction-limited slide.
std::vector<FitParameter> fit_parameters(const PlantConfig& start);

/// Residuals of every window and horizon: (dx, dy, yaw_scale dyaw, velocity_scale (dv, dvy),
/// velocity_scale yaw_scale dw) per point.
std::vector<double> calibration_residuals(const PlantConfig& fast, const std::vector<CommandSequence>& sequences,
                                          const std::vector<RecordedRun>& reference, const CalibrationOptions& options);

struct ErrorSummary {
  std::string kind;          // a sequence kind, or "all"
  double position_rms = 0.0; // m
  double yaw_rms = 0.0;      // rad
  double speed_rms = 0.0;    // m/s (forward and lateral)
  double yaw_rate_rms = 0.0; // rad/s
  double along_bias = 0.0;   // m, mean position error along the reference's heading (+: ahead)
  double outward_bias = 0.0; // m, mean error across it, + outside the reference's turn
  int points = 0;
};
/// RMS errors per sequence kind (and "all" last), over the same windows and horizons as the fit.
std::vector<ErrorSummary> calibration_errors(const PlantConfig& fast, const std::vector<CommandSequence>& sequences,
                                             const std::vector<RecordedRun>& reference, const CalibrationOptions& options);

struct FitResult {
  PlantConfig fitted;
  double cost_before = 0.0;  // RMS of the residuals
  double cost_after = 0.0;
  int iterations = 0;
};
/// Fits fit_parameters() starting from `start` (the other fields are kept). Deterministic.
FitResult fit_fast_plant(const PlantConfig& start, const std::vector<CommandSequence>& sequences,
                         const std::vector<RecordedRun>& reference, const CalibrationOptions& options);

}  // namespace ddpnav
