#include "bench/calibration_report.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bench/svg_plot.hpp"
#include "sim/simulation_config.hpp"

namespace ddpnav {
namespace {

SimulationConfig profile_config(const ConfigStore& base, const std::string& profile) {
  ConfigStore store = base;
  store.add_override("plant.profile=" + profile);
  return SimulationConfig::from_config(store);
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write");
}

std::string number(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

/// One time series of a recorded run (per control tick).
std::vector<std::pair<double, double>> series(const RecordedRun& run, double rate, double (*get)(const PlantState&)) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t k = 0; k < run.states.size(); ++k) out.emplace_back(static_cast<double>(k) / rate, get(run.states[k]));
  return out;
}

/// Three charts (yaw rate, lateral velocity, forward speed against time), one <svg> each.
std::vector<std::pair<std::string, std::string>> sequence_plots(const CommandSequence& seq, const RecordedRun& ode,
                                                                const RecordedRun& fast, const RecordedRun& ideal, double rate) {
  std::vector<std::pair<std::string, std::string>> svg;
  const double duration = static_cast<double>(seq.commands.size()) / rate;
  struct Panel {
    const char* file;
    const char* label;
    double (*get)(const PlantState&);
    double lo, hi;
  };
  const Panel panels[] = {
      {"yaw-rate", "yaw rate (rad/s)", [](const PlantState& s) { return s.angular_velocity; }, -5.0, 5.0},
      {"lateral", "lateral velocity (m/s)", [](const PlantState& s) { return s.lateral_velocity; }, -1.0, 1.0},
      {"speed", "forward speed (m/s)", [](const PlantState& s) { return s.linear_velocity; }, -1.0, 2.5},
  };
  for (const Panel& p : panels) {
    LineChart chart;
    chart.title = seq.name + ": " + p.label;
    chart.x_label = "time (s), open loop from rest";
    chart.y_label = p.label;
    chart.x_ticks = {0.0, duration / 2.0, duration};
    chart.y_min = p.lo;
    chart.y_max = p.hi;
    chart.series = {{"ode", "#d62728", series(ode, rate, p.get)},
                    {"gazebo (fitted fast)", "#1f77b4", series(fast, rate, p.get)},
                    {"ideal", "#7f7f7f", series(ideal, rate, p.get), true}};
    svg.emplace_back(p.file, svg_line_chart(chart));
  }
  return svg;
}

std::string error_table(const std::vector<std::pair<std::string, std::vector<ErrorSummary>>>& rows) {
  std::ostringstream s;
  s << "| plant | sequences | position RMS (m) | yaw RMS (rad) | speed RMS (m/s) | yaw-rate RMS (rad/s) | mean along (m) | "
       "mean outward (m) | points |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [plant, errors] : rows)
    for (const ErrorSummary& e : errors)
      s << "| " << plant << " | " << e.kind << " | " << number(e.position_rms, 3) << " | " << number(e.yaw_rms, 3) << " | "
        << number(e.speed_rms, 3) << " | " << number(e.yaw_rate_rms, 3) << " | " << number(e.along_bias, 2) << " | "
        << number(e.outward_bias, 2) << " | " << e.points << " |\n";
  return s.str();
}

}  // namespace

std::string fast_profile_yaml(const PlantConfig& c, const std::string& header_comment) {
  std::ostringstream s;
  s << std::setprecision(6);
  const bool skid = c.skid_friction > 0.0;
  const char* kin = skid ? "; not used while skid.friction > 0\n" : "; fitted\n";
  const char* dyn = skid ? "; fitted\n" : "; not fitted (skid off)\n";
  s << header_comment << "model: fast\n"
    << "tracking:\n"
    << "  velocity_time_constant: " << c.velocity_time_constant << "   # s, [0, 2]; fitted\n"
    << "  # Assumption: one 50 ms period for move_base's cycle and the ROS transport, as in the ode profile.\n"
    << "  command_latency_cycles: " << c.command_latency_cycles << "   # [0, 10]\n"
    << "slip:\n"
    << "  yaw_rate_efficiency: " << c.yaw_rate_efficiency << "   # [0.5, 1.5]" << kin
    << "  yaw_rate_gain_at_speed: " << c.yaw_rate_gain_at_speed << "   # [0.3, 3]" << kin
    << "  yaw_rate_speed_scale: " << c.yaw_rate_speed_scale << "   # m/s, [0.01, 10]" << kin
    << "  lateral_slip_coefficient: " << c.lateral_slip_coefficient << "   # s, [0, 0.2]" << kin
    << "  max_lateral_acceleration: " << c.max_lateral_acceleration << "   # m/s^2, [0, 100]" << kin
    << "  lateral_slip_velocity: " << c.lateral_slip_velocity << "   # m/s, [0.001, 2]" << kin
    << "skid:\n"
    << "  friction: " << c.skid_friction << "   # [0, 5]" << dyn
    << "  slip_velocity: " << c.skid_slip_velocity << "   # m/s, [0.005, 1]" << dyn
    << "  yaw_inertia_ratio: " << c.skid_yaw_inertia_ratio << "   # m^2, [0.005, 0.5]" << dyn
    << "  contact_track: " << c.skid_contact_track << "   # m, [0.1, 1]" << dyn
    << "  contact_wheelbase: " << c.skid_contact_wheelbase << "   # m, [0, 1]" << dyn
    << "  # diff_drive_controller: 1.5 x 0.37559 (jackal_control control.yaml, URDF).\n"
    << "  wheel_separation: " << c.skid_wheel_separation << "   # m, [0.1, 2]\n"
    << "  # The ODE profile's friction pyramid axes (world, a choice; see ode.yaml).\n"
    << "  friction_axes: " << (c.skid_world_axes ? "world" : "isotropic") << "   # world | isotropic\n"
    << "noise:\n"
    << "  # Gazebo's Jackal has no velocity noise: 0.\n"
    << "  linear_velocity: " << c.linear_velocity_noise << "   # relative std, [0, 0.5]\n"
    << "  angular_velocity: " << c.angular_velocity_noise << "   # relative std, [0, 0.5]\n"
    << "  correlation_time: " << c.noise_correlation_time << "   # s, [0.001, 10]\n"
    << "odometry:\n"
    << "  # As the ode profile: the hector IMU's 0.005 rad/s rate noise (jackal.gazebo); the pose drifts\n"
    << "  # by itself (wheel speed integrated along the IMU yaw misses the slide).\n"
    << "  position_noise: " << c.odom_position_noise << "   # m, [0, 1]\n"
    << "  yaw_noise: " << c.odom_yaw_noise << "   # rad, [0, 0.5]\n"
    << "  linear_velocity_noise: " << c.odom_linear_velocity_noise << "   # m/s, [0, 1]\n"
    << "  angular_velocity_noise: " << c.odom_angular_velocity_noise << "   # rad/s, [0, 2]\n"
    << "  linear_scale_error: " << c.odom_linear_scale_error << "   # relative, [-0.2, 0.2]\n"
    << "  yaw_drift_rate: " << c.odom_yaw_drift_rate << "   # rad/s, [-0.1, 0.1]\n";
  return s.str();
}

namespace {

/// Command sequences and the reference plant's recorded response to each.
struct RecordedSet {
  std::vector<CommandSequence> sequences;
  std::vector<RecordedRun> runs;
};

RecordedSet record_reference(const SimulationConfig& reference, std::vector<CommandSequence> sequences,
                             const CalibrationOptions& options, std::uint64_t seed) {
  RecordedSet set{std::move(sequences), {}};
  const World open_field = make_world_from_cylinders({}, "calibration");
  for (const CommandSequence& seq : set.sequences) {
    const auto plant = make_plant(reference, open_field, seed);
    set.runs.push_back(record_run(*plant, seq, options.control_rate, options.physics_rate));
  }
  return set;
}

/// The fit's sequence kinds and "all", then the held-out kinds (their own "all" left out).
std::vector<ErrorSummary> fit_and_held_out_errors(const PlantConfig& plant, const RecordedSet& fit,
                                                  const RecordedSet& held_out, const CalibrationOptions& options) {
  std::vector<ErrorSummary> rows = calibration_errors(plant, fit.sequences, fit.runs, options);
  std::vector<ErrorSummary> extra = calibration_errors(plant, held_out.sequences, held_out.runs, options);
  extra.pop_back();
  for (ErrorSummary& e : extra) e.kind += " (held out)";
  rows.insert(rows.end(), extra.begin(), extra.end());
  return rows;
}

/// Open-loop plots of the named sequences of `set`: reference against fitted against ideal.
void write_plots(std::ostringstream& md, const std::string& out_dir, const RecordedSet& set,
                 const std::set<std::string>& names, const PlantConfig& fitted, const PlantConfig& ideal,
                 const CalibrationOptions& options) {
  for (std::size_t i = 0; i < set.sequences.size(); ++i) {
    const std::string& name = set.sequences[i].name;
    if (!names.contains(name)) continue;
    Plant fast(fitted, 1), exact(ideal, 1);
    const RecordedRun f = record_run(fast, set.sequences[i], options.control_rate, options.physics_rate);
    const RecordedRun e = record_run(exact, set.sequences[i], options.control_rate, options.physics_rate);
    md << "- " << name << ":";
    for (const auto& [panel, svg] : sequence_plots(set.sequences[i], set.runs[i], f, e, options.control_rate)) {
      const std::string file = "plots/" + name + "-" + panel + ".svg";
      write_file(out_dir + "/" + file, svg);
      md << " [" << panel << "](" << file << ")";
    }
    md << "\n";
  }
}

}  // namespace

void run_calibration(const ConfigStore& store, const CalibrateOptions& o, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const SimulationConfig reference = profile_config(store, o.reference_profile);
  const SimulationConfig start = profile_config(store, o.start_profile);
  if (start.plant_model != SimulationConfig::PlantModelKind::fast)
    throw ConfigError("calibrate: the start profile '" + o.start_profile + "' must be a fast-plant profile");
  CalibrationOptions options;
  options.control_rate = start.control_rate;
  options.physics_rate = start.physics_rate;
  const RecordedSet fit_set = record_reference(reference, calibration_sequences(options.control_rate, o.seed), options, o.seed);
  const FitResult fit = fit_fast_plant(start.plant, fit_set.sequences, fit_set.runs, options);
  const RecordedSet held_out = record_reference(reference, validation_sequences(options.control_rate, o.seed), options, o.seed);
  // The exact plant (the shipped `ideal` profile) under the start profile's limits.
  PlantConfig ideal = profile_config(store, "ideal").plant;
  ideal.max_linear_velocity = start.plant.max_linear_velocity;
  ideal.max_angular_velocity = start.plant.max_angular_velocity;
  ideal.max_linear_acceleration = start.plant.max_linear_acceleration;
  ideal.max_angular_acceleration = start.plant.max_angular_acceleration;

  std::filesystem::create_directories(o.out_dir + "/plots");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::size_t n_fit = fit_set.sequences.size();
  std::ostringstream header;
  header << "# The fast plant (src/sim/plant.hpp) fitted to the '" << o.reference_profile
         << "' profile by `ddpnav calibrate` (docs/PLANT.md):\n# " << n_fit
         << " command sequences, residual RMS " << number(fit.cost_before) << " -> " << number(fit.cost_after)
         << " (start: '" << o.start_profile << "'), seed " << o.seed << ".\n";
  write_file(o.out_dir + "/gazebo.yaml", fast_profile_yaml(fit.fitted, header.str()));

  std::ostringstream md;
  md << "# Calibration: fast plant fitted to `" << o.reference_profile << "`\n\n"
     << n_fit << " sequences at " << options.control_rate << " Hz; windows of " << options.window
     << " s every " << options.window_stride << " s, each starting the fast plant from the reference state; errors at "
     << "horizons 0.5, 1, 1.5, 2 s. Residual RMS " << number(fit.cost_before) << " -> " << number(fit.cost_after) << " after "
     << fit.iterations << " Levenberg-Marquardt iterations (" << number(seconds, 3) << " s).\n\n"
     << "| parameter | start | fitted |\n|---|---|---|\n";
  for (const FitParameter& p : fit_parameters(start.plant))
    md << "| " << p.key << " | " << number(start.plant.*(p.field)) << " | " << number(fit.fitted.*(p.field)) << " |\n";
  md << "\n" << error_table({{"gazebo (fitted)", fit_and_held_out_errors(fit.fitted, fit_set, held_out, options)},
                             {o.start_profile + " (start)", fit_and_held_out_errors(start.plant, fit_set, held_out, options)},
                             {"ideal", fit_and_held_out_errors(ideal, fit_set, held_out, options)}});
  md << "\nThe held-out rows are " << held_out.sequences.size() << " sequences not used by the fit, as a navigating "
     << "planner commands (`validation_sequences`, src/sim/calibration.hpp). The mean along and outward "
     << "errors are signed (+: the fast plant ahead of the reference, outside its turn): a bias there "
     << "would show in episodes where RMS alone does not.\n";
  md << "\nPlots (open loop from rest, whole sequence):\n\n";
  write_plots(md, o.out_dir, fit_set, {"step-w-4.0-in-place", "chirp-w-at-1.0", "random-0"}, fit.fitted, ideal, options);
  write_plots(md, o.out_dir, held_out, {"drive-0-at-2.0"}, fit.fitted, ideal, options);
  write_file(o.out_dir + "/calibration.md", md.str());
  log << "calibrate: residual RMS " << number(fit.cost_before) << " -> " << number(fit.cost_after) << "; wrote "
      << o.out_dir << "/gazebo.yaml and calibration.md (" << number(seconds, 3) << " s)\n";
}

}  // namespace ddpnav
