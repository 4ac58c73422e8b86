// YAML configuration with --set overrides, read the way the CLI reads it: a ConfigStore over a copy
// of the shipped config directory, one file replaced by the input, the overrides applied, then
// validate_configuration (every file, every planner). Input: one byte choosing the file, its YAML
// text, optionally "%%\n" and one FILE.KEY=VALUE override per line. Accepted failure: ConfigError.
// On success the simulation configuration passes its own validate() and the robot's limits are
// finite and ordered.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/episode_job.hpp"
#include "fuzz_support.hpp"
#include "model/robot_spec.hpp"
#include "sim/simulation_config.hpp"

namespace {

namespace fs = std::filesystem;

struct ShippedConfig {
  fs::path dir;
  std::vector<std::string> stems;
  std::vector<std::string> texts;
};

// The shipped files, copied once into the scratch directory; their texts are kept to restore the
// file an input replaced.
const ShippedConfig& shipped() {
  static const ShippedConfig config = [] {
    ShippedConfig c;
    c.dir = ddpnav::fuzz::scratch_dir() / "config";
    // Every file, plant profiles (plants/NAME.yaml) included; the input's first byte indexes them in
    // this sorted order (scripts/fuzz_corpus.sh).
    const fs::path shipped_dir = ddpnav::ConfigStore::default_directory();
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(shipped_dir))
      if (entry.path().extension() == ".yaml") files.push_back(fs::relative(entry.path(), shipped_dir));
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      std::ifstream in(shipped_dir / file, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      c.stems.push_back((file.parent_path() / file.stem()).string());
      c.texts.push_back(text.str());
      ddpnav::fuzz::write_file(c.dir / file, c.texts.back());
    }
    if (c.stems.empty()) ddpnav::fuzz::contract_broken("no shipped configuration found (fuzz harness, not a finding)");
    return c;
  }();
  return config;
}

void check_loaded(const ddpnav::ConfigStore& store) {
  using namespace ddpnav;
  validate_configuration(store);
  const SimulationConfig simulation = SimulationConfig::from_config(store);
  try {
    simulation.validate();
  } catch (const std::invalid_argument& e) {
    fuzz::contract_broken(std::string("plant/lidar values the loader accepted fail validate(): ") + e.what());
  }
  const RobotSpec robot = RobotSpec::from_config(store.get("robot"));
  fuzz::require(std::isfinite(robot.limits.max_linear_velocity) && robot.limits.max_linear_velocity > 0.0 &&
                    robot.limits.min_linear_velocity <= 0.0 && robot.footprint.length > 0.0 && robot.footprint.width > 0.0,
                "robot limits out of range were accepted");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ddpnav;
  if (size < 1) return 0;
  const ShippedConfig& config = shipped();
  const std::size_t which = data[0] % config.stems.size();
  const fuzz::Parts parts = fuzz::split_parts(data + 1, size - 1);
  const fs::path file = config.dir / (config.stems[which] + ".yaml");
  fuzz::write_file(file, parts.first);
  fuzz::expect_only<ConfigError>([&] {
    ConfigStore store(config.dir.string());
    std::size_t start = 0;
    const std::string_view overrides = parts.second;
    while (parts.found && start < overrides.size()) {
      const std::size_t nl = std::min(overrides.find('\n', start), overrides.size());
      store.add_override(std::string(overrides.substr(start, nl - start)));
      start = nl + 1;
    }
    check_loaded(store);
  });
  fuzz::write_file(file, config.texts[which]);
  return 0;
}
