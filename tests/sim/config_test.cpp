#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/simulation_config.hpp"
#include "test_util.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

TEST(SimulationConfigFiles, ShippedFilesLoad) {
  const ConfigStore store;
  const SimulationConfig c = SimulationConfig::from_config(store);
  EXPECT_EQ(c.physics_rate, 200.0);
  EXPECT_EQ(c.control_rate, 20.0);
  EXPECT_EQ(c.lidar.rate, 50.0);
  EXPECT_EQ(c.timeout, 100.0);
  EXPECT_EQ(c.goal_tolerance, 1.0);
  EXPECT_EQ(c.motion_threshold, 0.1);
  EXPECT_EQ(c.body_geometry.chassis_length, 0.420);
  EXPECT_EQ(c.body_geometry.wheel_y, 0.187795);
  EXPECT_NEAR(c.body_geometry.body().envelope().length, 0.458, 1e-12);
  EXPECT_NEAR(c.body_geometry.body().envelope().width, 0.41559, 1e-12);
  EXPECT_EQ(c.plant.max_linear_velocity, 2.0);
  EXPECT_EQ(c.plant.max_angular_acceleration, 25.0);
  EXPECT_EQ(c.plant_profile, "gazebo");
  EXPECT_EQ(c.plant_model, SimulationConfig::PlantModelKind::fast);
  EXPECT_EQ(c.plant.command_latency_cycles, 1);
  EXPECT_EQ(c.lidar.beams, 720);
  EXPECT_EQ(c.lidar.range_noise_stddev, 0.001);
  EXPECT_EQ(c.lidar.mount.x, 0.055);
  EXPECT_NO_THROW(c.validate());
  // Every key in both files is read (no typos, nothing dead).
  EXPECT_TRUE(store.get("plant").unused_keys().empty());
  EXPECT_TRUE(store.get("lidar").unused_keys().empty());
  EXPECT_TRUE(store.get("plants/gazebo").unused_keys().empty());
}

TEST(SimulationConfigFiles, EveryShippedProfileLoadsAndReadsAllItsKeys) {
  const ConfigStore probe;
  const std::vector<std::string> names = plant_profile_names(probe);
  EXPECT_EQ(names, (std::vector<std::string>{"field", "gazebo", "ideal", "ode"}));
  for (const auto& name : names) {
    ConfigStore store;
    store.add_override("plant.profile=" + name);
    const SimulationConfig c = SimulationConfig::from_config(store);
    EXPECT_EQ(c.plant_profile, name);
    EXPECT_NO_THROW(c.validate()) << name;
    EXPECT_TRUE(store.get("plants/" + name).unused_keys().empty()) << name;
    EXPECT_EQ(c.plant_model == SimulationConfig::PlantModelKind::ode, name == "ode");
  }
}

// field.yaml is gazebo.yaml plus hardware effects; its fitted values are copies, so a refit of
// gazebo.yaml (ddpnav calibrate) that is not carried over to field.yaml fails here.
TEST(SimulationConfigFiles, FieldKeepsGazebosFittedDynamics) {
  const auto load = [](const std::string& name) {
    ConfigStore store;
    store.add_override("plant.profile=" + name);
    return SimulationConfig::from_config(store).plant;
  };
  const PlantConfig gazebo = load("gazebo");
  const PlantConfig field = load("field");
  EXPECT_EQ(field.velocity_time_constant, gazebo.velocity_time_constant);
  EXPECT_EQ(field.yaw_rate_efficiency, gazebo.yaw_rate_efficiency);
  EXPECT_EQ(field.yaw_rate_gain_at_speed, gazebo.yaw_rate_gain_at_speed);
  EXPECT_EQ(field.yaw_rate_speed_scale, gazebo.yaw_rate_speed_scale);
  EXPECT_EQ(field.lateral_slip_coefficient, gazebo.lateral_slip_coefficient);
  EXPECT_EQ(field.max_lateral_acceleration, gazebo.max_lateral_acceleration);
  EXPECT_EQ(field.lateral_slip_velocity, gazebo.lateral_slip_velocity);
  EXPECT_EQ(field.skid_friction, gazebo.skid_friction);
  EXPECT_EQ(field.skid_slip_velocity, gazebo.skid_slip_velocity);
  EXPECT_EQ(field.skid_yaw_inertia_ratio, gazebo.skid_yaw_inertia_ratio);
  EXPECT_EQ(field.skid_contact_track, gazebo.skid_contact_track);
  EXPECT_EQ(field.skid_contact_wheelbase, gazebo.skid_contact_wheelbase);
  EXPECT_EQ(field.skid_wheel_separation, gazebo.skid_wheel_separation);
  EXPECT_EQ(field.skid_world_axes, gazebo.skid_world_axes);
  // What field adds on top: more latency, odometry drift (the laser noise is in SimulationConfig).
  EXPECT_GT(field.command_latency_cycles, gazebo.command_latency_cycles);
  EXPECT_NE(field.odom_linear_scale_error, 0.0);
  EXPECT_NE(field.odom_yaw_drift_rate, 0.0);
}

TEST(SimulationConfigFiles, BadProfilesNameTheProblem) {
  const auto error = [](const std::string& profile) {
    ConfigStore store;
    store.add_override("plant.profile=" + profile);
    try {
      SimulationConfig::from_config(store);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("gazebo2"), ::testing::AllOf(::testing::HasSubstr("unknown plant profile 'gazebo2'"),
                                                 ::testing::HasSubstr("ideal")));
  const test::ScratchDir dir;
  const std::string missing = dir.write("p.yaml", "model: fast\ntracking:\n  velocity_time_constant: 0.1\n");
  EXPECT_THAT(error(missing), ::testing::AllOf(::testing::HasSubstr("p.yaml"), ::testing::HasSubstr("command_latency_cycles")));
  const std::string bad_model = dir.write("m.yaml", "model: gazebo\n");
  EXPECT_THAT(error(bad_model), ::testing::HasSubstr("model"));
  EXPECT_THAT(error(dir.path("absent.yaml")), ::testing::HasSubstr("absent.yaml"));
  ConfigStore store;
  store.add_override("plants/ode.ode.iterations=0");
  store.add_override("plant.profile=ode");
  EXPECT_THROW(SimulationConfig::from_config(store), ConfigError);
}

TEST(SimulationConfigFiles, IdealSwitchAndOverrides) {
  ConfigStore store;
  store.add_override("plant.profile=ideal");
  store.add_override("plant.limits.max_linear_velocity=1.5");
  const SimulationConfig c = SimulationConfig::from_config(store);
  EXPECT_EQ(c.plant.velocity_time_constant, 0.0);
  EXPECT_EQ(c.plant.command_latency_cycles, 0);
  EXPECT_EQ(c.plant.linear_velocity_noise, 0.0);
  EXPECT_EQ(c.plant.max_linear_velocity, 1.5);
  EXPECT_EQ(c.lidar.range_noise_stddev, 0.0);  // the ideal profile's laser section
}

TEST(SimulationConfigFiles, OutOfRangeValuesNameFileAndKey) {
  const auto error = [](const std::string& assignment) {
    ConfigStore store;
    store.add_override(assignment);
    try {
      SimulationConfig::from_config(store);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("plant.rates.physics=50"), ::testing::AllOf(::testing::HasSubstr("plant.yaml"), ::testing::HasSubstr("rates.physics")));
  EXPECT_THAT(error("plants/gazebo.slip.yaw_rate_efficiency=3"), ::testing::AllOf(::testing::HasSubstr("gazebo.yaml"), ::testing::HasSubstr("slip.yaw_rate_efficiency")));
  EXPECT_THAT(error("lidar.range_noise_stddev=-1"), ::testing::HasSubstr("lidar.yaml"));
  EXPECT_THAT(error("lidar.angle_max=-2.5"), ::testing::HasSubstr("angle_max"));
  EXPECT_THAT(error("lidar.rate=500"), ::testing::HasSubstr("rates.physics"));
  EXPECT_THAT(error("plant.rates.control=300"), ::testing::HasSubstr("rates.control"));
}

TEST(SimulationConfigFiles, IdealIsExactButKeepsLimits) {
  const SimulationConfig c = test::shipped_simulation("ideal");
  EXPECT_EQ(c.plant.yaw_rate_efficiency, 1.0);
  EXPECT_EQ(c.plant.lateral_slip_coefficient, 0.0);
  EXPECT_EQ(c.lidar.range_noise_stddev, 0.0);
  EXPECT_EQ(c.plant.max_linear_acceleration, 20.0);
  EXPECT_EQ(c.plant.max_angular_velocity, 4.0);
  EXPECT_EQ(c.timeout, 100.0);
}

}  // namespace
}  // namespace ddpnav
