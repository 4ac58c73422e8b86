#include "render/renderer.hpp"
#include "../barn_data.hpp"
#include "../shipped_config.hpp"

#include <cairo.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace ddpnav {
namespace {

namespace fs = std::filesystem;

struct Pixel {
  int r = 0, g = 0, b = 0;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> data;  // 0xAARRGGBB, row-major
  Pixel at(Vec2 p) const {
    const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
    EXPECT_TRUE(x >= 0 && x < width && y >= 0 && y < height) << "pixel (" << x << ", " << y << ") outside";
    if (x < 0 || x >= width || y < 0 || y >= height) return {};
    const std::uint32_t v = data[static_cast<std::size_t>(y) * width + x];
    return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff), static_cast<int>(v & 0xff)};
  }
};

Image read_png(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  Image img;
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    ADD_FAILURE() << "cannot read " << path << ": " << cairo_status_to_string(cairo_surface_status(s));
    cairo_surface_destroy(s);
    return img;
  }
  cairo_surface_flush(s);
  img.width = cairo_image_surface_get_width(s);
  img.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* bytes = cairo_image_surface_get_data(s);
  img.data.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      img.data[static_cast<std::size_t>(y) * img.width + x] =
          *reinterpret_cast<const std::uint32_t*>(bytes + static_cast<std::size_t>(y) * stride + 4 * x);
  cairo_surface_destroy(s);
  return img;
}

Pixel to_pixel(Rgb c) {
  return {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
          static_cast<int>(std::lround(c.b * 255))};
}

::testing::AssertionResult close_to(Pixel got, Rgb want, int tolerance = 3) {
  const Pixel w = to_pixel(want);
  if (std::abs(got.r - w.r) <= tolerance && std::abs(got.g - w.g) <= tolerance && std::abs(got.b - w.b) <= tolerance)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pixel (" << got.r << ", " << got.g << ", " << got.b << ") is not ("
                                       << w.r << ", " << w.g << ", " << w.b << ") +- " << tolerance;
}

bool is_background(Pixel p) { return p.r == 255 && p.g == 255 && p.b == 255; }

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ddpnav_render_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// What the episodes of the shipped configuration draw: plant.yaml's collision body and goal circle.
RenderOptions harness_options() { return harness_render_options(test::shipped_simulation("gazebo")); }

// A small BARN-frame world: two obstacles, two wall cylinders (containment and border row).
World small_world() {
  World w;
  w.name = "test-world";
  w.start = {-2.25, 3.0, 1.57};
  w.goal = {-2.25, 13.0};
  w.cylinders = {{{-1.0, 8.0}, 0.15}, {{-3.5, 10.0}, 0.075}, {{-0.075, 0.075}, 0.075}, {{-4.425, 6.0}, 0.075}};
  w.cylinder_kinds = {CylinderKind::obstacle, CylinderKind::obstacle, CylinderKind::containment, CylinderKind::border};
  w.reference_path = {{-2.0, 5.0}, {-2.0, 12.0}};
  w.path_length = 10.0;
  w.optimal_time = 5.0;
  return w;
}

// Straight along +y from the start at `speed` (m/s), one pose and one command per 0.05 s cycle.
EpisodeResult straight_run(double speed, double command, double end_y) {
  EpisodeResult r;
  r.status = EpisodeStatus::success;
  const double dt = 0.05;
  for (double y = 3.0; y <= end_y + 1e-9; y += speed * dt) {
    r.trajectory.push_back({-2.25, y, 1.57});
    r.commands.push_back({command, 0.0});
  }
  r.final_pose = r.trajectory.back();
  r.cycles = static_cast<int>(r.trajectory.size());
  r.time = r.sim_time = r.cycles * dt;
  r.optimal_time = 5.0;
  r.score = r.optimal_time / std::clamp(r.time, 2.0 * r.optimal_time, 8.0 * r.optimal_time);
  r.distance_travelled = end_y - 3.0;
  return r;
}

TEST_F(RenderTest, EpisodePngHasLayoutSizeAndShowsWhatHappened) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  options.title = "DDP 1.0 m/s";
  options.speed_scale_max = 2.0;
  const std::string png = file("episode.png");
  render_episode(world, result, options, png);
  ASSERT_TRUE(fs::exists(png));

  const RenderLayout layout = compute_render_layout(world, &result, options);
  // The world spans y in [0, 14] (containment cylinder at y = 0.075 - 0.075, goal circle to 14):
  // 14 m + 2 x 0.3 m margin at 60 px/m, laid out along the horizontal because y is the long axis.
  EXPECT_TRUE(layout.rotated);
  EXPECT_NEAR(layout.map_width, 14.6 * 60.0, 1e-6);
  EXPECT_NEAR(layout.map_height, (4.5 + 0.6) * 60.0, 1e-6);
  const Image img = read_png(png);
  EXPECT_EQ(img.width, layout.width);
  EXPECT_EQ(img.height, layout.height);
  EXPECT_GE(img.width, static_cast<int>(layout.map_width));
  EXPECT_GT(img.height, static_cast<int>(layout.map_height));

  // +y runs right and x runs down (right-handed, -x up).
  EXPECT_GT(layout.to_pixel({-2.25, 8.0}).x, layout.to_pixel({-2.25, 4.0}).x);
  EXPECT_GT(layout.to_pixel({-1.0, 8.0}).y, layout.to_pixel({-3.0, 8.0}).y);

  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-1.0, 8.0})), render_colours::obstacle));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-3.5, 10.0})), render_colours::obstacle));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-4.425, 6.0})), render_colours::wall));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-0.075, 0.075})), render_colours::wall));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel(world.goal)), render_colours::goal));
  // 1 m/s on a 0..2 m/s scale: the middle of the colour scale (quantised to 48 steps).
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-2.25, 7.0})), speed_colour(0.5), 6));
  EXPECT_TRUE(is_background(img.at(layout.to_pixel({-3.5, 5.5}))));
  // Inside the 1 m success circle, away from the marker: a light green tint, not white.
  const Pixel tint = img.at(layout.to_pixel({-2.25, 13.6}));
  EXPECT_FALSE(is_background(tint));
  EXPECT_GT(tint.g, tint.r);
  // The robot body at the end (success): translucent grey, not red.
  const Pixel body = img.at(layout.to_pixel({-2.25 + 0.15, 12.0 - 0.1}));
  EXPECT_FALSE(is_background(body));
  EXPECT_LT(std::abs(body.r - body.g), 25);
}

TEST_F(RenderTest, SpeedColourComesFromPositionsOrCommands) {
  const World world = small_world();
  // Poses advance 1 m/s while the commands ask for 2 m/s (a lagging plant).
  const EpisodeResult result = straight_run(1.0, 2.0, 12.0);
  RenderOptions options = harness_options();
  options.speed_scale_max = 2.0;
  render_episode(world, result, options, file("pos.png"));
  options.speed_source = SpeedSource::commands;
  render_episode(world, result, options, file("cmd.png"));
  const RenderLayout layout = compute_render_layout(world, &result, options);
  EXPECT_TRUE(close_to(read_png(file("pos.png")).at(layout.to_pixel({-2.25, 7.0})), speed_colour(0.5), 6));
  EXPECT_TRUE(close_to(read_png(file("cmd.png")).at(layout.to_pixel({-2.25, 7.0})), speed_colour(1.0), 3));
}

TEST_F(RenderTest, AutomaticSpeedScaleRoundsTopSpeedUpToHalfMetre) {
  const World world = small_world();
  RenderOptions options = harness_options();
  EXPECT_DOUBLE_EQ(compute_render_layout(world, nullptr, options).speed_scale_max, 0.0);
  const EpisodeResult slow = straight_run(0.2, 0.2, 6.0);
  EXPECT_DOUBLE_EQ(compute_render_layout(world, &slow, options).speed_scale_max, 0.5);
  const EpisodeResult one = straight_run(1.0, 1.0, 6.0);
  EXPECT_DOUBLE_EQ(compute_render_layout(world, &one, options).speed_scale_max, 1.0);
  const EpisodeResult fast = straight_run(1.2, 1.2, 6.0);
  EXPECT_DOUBLE_EQ(compute_render_layout(world, &fast, options).speed_scale_max, 1.5);
}

TEST_F(RenderTest, SpeedColourIsPlasmaLikeAndClamped) {
  const Rgb slow = speed_colour(0.0), fast = speed_colour(1.0);
  EXPECT_GT(slow.b, slow.r);  // deep blue
  EXPECT_GT(fast.r, fast.b);  // orange
  const Rgb below = speed_colour(-1.0), above = speed_colour(7.0), nan = speed_colour(std::nan(""));
  EXPECT_DOUBLE_EQ(below.r, slow.r);
  EXPECT_DOUBLE_EQ(above.g, fast.g);
  EXPECT_DOUBLE_EQ(nan.b, slow.b);
}

TEST_F(RenderTest, CollisionDrawsRedBodyAndRingsTheCylinderHit) {
  const World world = small_world();
  EpisodeResult result;
  result.status = EpisodeStatus::collision;
  // Drive from the start to 0.3 m short of the obstacle at (-1, 8), r = 0.15: the body's front edge
  // (0.229 m ahead) overlaps the cylinder.
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    result.trajectory.push_back({-2.25 + 1.25 * t, 3.0 + 4.7 * t, 1.5708});
  }
  result.final_pose = {-1.0, 7.7, 1.5708};
  RenderOptions options = harness_options();
  const std::string png = file("collision.png");
  render_episode(world, result, options, png);
  const RenderLayout layout = compute_render_layout(world, &result, options);
  const Image img = read_png(png);
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-1.0 + 0.1, 7.6})), render_colours::collision_body));
  // The ring around the cylinder hit: 3.5 px outside its edge, on the side away from the robot.
  const Vec2 centre = layout.to_pixel({-1.0, 8.0});
  const Pixel ring = img.at({centre.x + 0.15 * layout.pixels_per_metre + 3.5, centre.y});
  EXPECT_GT(ring.r, 160);
  EXPECT_LT(ring.g, 110);
  // The other obstacle is not ringed.
  const Vec2 other = layout.to_pixel({-3.5, 10.0});
  EXPECT_TRUE(is_background(img.at({other.x + 0.075 * layout.pixels_per_metre + 3.5, other.y})));
}

TEST_F(RenderTest, RolloutsAreDrawnInTheOdometryFramePlacedInTheWorld) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  options.odom_in_world = {world.start.x, world.start.y, 0.0};  // odom starts at the spawn pose
  RolloutSnapshot snap;
  snap.cycle = 50;
  snap.pose = {0.0, 2.5, 1.57};
  for (int i = 0; i <= 15; ++i) snap.chosen.push_back({-0.1 * i, 2.5, 3.14});  // sideways to world x -3.75
  TrajectorySample valid, invalid;
  for (int i = 0; i <= 15; ++i) {
    valid.poses.push_back({1.0, 2.5 + 0.1 * i, 1.57});    // world x = -1.25, y 5.5 .. 7.0
    invalid.poses.push_back({1.5, 2.5 + 0.1 * i, 1.57});  // world x = -0.75
  }
  invalid.valid = false;
  snap.samples = {valid, invalid};
  snap.local_goal = {-1.5, 4.5};  // world (-3.75, 7.5)
  options.rollouts.push_back(snap);
  options.global_path = {{0.0, 0.0}, {0.5, 5.0}, {0.0, 10.0}};
  const std::string png = file("rollouts.png");
  render_episode(world, result, options, png);
  const RenderLayout layout = compute_render_layout(world, &result, options);
  const Image img = read_png(png);

  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-3.2, 5.5})), render_colours::chosen, 4));
  const Pixel v = img.at(layout.to_pixel({-1.25, 6.3}));
  EXPECT_GT(v.b, v.r + 20) << v.r << " " << v.g << " " << v.b;
  const Pixel x = img.at(layout.to_pixel({-0.75, 6.3}));
  EXPECT_GT(x.r, x.b + 20) << x.r << " " << x.g << " " << x.b;
  const Pixel goal_ring = img.at(layout.to_pixel({-3.75, 7.5}) + Vec2{6.0, 0.0});
  EXPECT_FALSE(is_background(goal_ring));
  EXPECT_GT(goal_ring.r, goal_ring.g + 40);
  EXPECT_GT(goal_ring.b, goal_ring.g + 40);
  // Nothing of the rollout appears where it would be without the odom -> world offset.
  EXPECT_TRUE(is_background(img.at(layout.to_pixel({-0.95, 2.5}))));
}

TEST_F(RenderTest, WorldPictureShowsObstaclesAndGoal) {
  const World world = small_world();
  RenderOptions options = harness_options();
  const std::string png = file("world.png");
  render_world(world, options, png);
  const RenderLayout layout = compute_render_layout(world, nullptr, options);
  const Image img = read_png(png);
  EXPECT_EQ(img.width, layout.width);
  EXPECT_EQ(img.height, layout.height);
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-1.0, 8.0})), render_colours::obstacle));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel(world.goal)), render_colours::goal));
  // No trajectory: the corridor the episode would drive is empty (between grid lines).
  EXPECT_TRUE(is_background(img.at(layout.to_pixel({-2.25, 7.5}))));
}

TEST_F(RenderTest, UnrotatedLayoutKeepsYUp) {
  const World world = small_world();
  RenderOptions options = harness_options();
  options.long_axis_horizontal = false;
  options.pixels_per_metre = 20;
  const RenderLayout layout = compute_render_layout(world, nullptr, options);
  EXPECT_FALSE(layout.rotated);
  EXPECT_NEAR(layout.map_width, 5.1 * 20.0, 1e-6);
  EXPECT_NEAR(layout.map_height, 14.6 * 20.0, 1e-6);
  EXPECT_LT(layout.to_pixel({-2.25, 8.0}).y, layout.to_pixel({-2.25, 4.0}).y);
  const std::string png = file("upright.png");
  render_world(world, options, png);
  const Image img = read_png(png);
  EXPECT_EQ(img.width, layout.width);
  EXPECT_EQ(img.height, layout.height);
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-1.0, 8.0})), render_colours::obstacle));
}

TEST_F(RenderTest, SvgIsWrittenForEpisodeAndWorld) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  options.title = "svg test";
  for (const std::string name : {"episode.svg", "world.SVG"}) {
    const std::string svg = file(name);
    if (name == "episode.svg") render_episode(world, result, options, svg);
    else render_world(world, options, svg);
    std::ifstream in(svg);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("<svg"), std::string::npos) << name;
    EXPECT_NE(text.str().find("</svg>"), std::string::npos) << name;
  }
}

TEST_F(RenderTest, SameInputGivesTheSamePng) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  render_episode(world, result, options, file("a.png"));
  render_episode(world, result, options, file("b.png"));
  std::ifstream a(file("a.png"), std::ios::binary), b(file("b.png"), std::ios::binary);
  const std::string da((std::istreambuf_iterator<char>(a)), {}), db((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(da.empty());
  EXPECT_EQ(da, db);
}

template <typename E, typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

TEST_F(RenderTest, BadExtensionThrowsNamingIt) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  std::string what = message_of<std::invalid_argument>([&] { render_episode(world, result, options, file("x.jpg")); });
  EXPECT_NE(what.find(".jpg"), std::string::npos) << what;
  what = message_of<std::invalid_argument>([&] { render_world(world, options, file("noext")); });
  EXPECT_NE(what.find("(none)"), std::string::npos) << what;
  EXPECT_FALSE(fs::exists(file("x.jpg")));
}

TEST_F(RenderTest, UnwritablePathThrowsNamingIt) {
  const World world = small_world();
  const EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  RenderOptions options = harness_options();
  for (const std::string path : {"/nonexistent-ddpnav-dir/out.png", "/nonexistent-ddpnav-dir/out.svg"}) {
    std::string what = message_of<std::runtime_error>([&] { render_episode(world, result, options, path); });
    EXPECT_NE(what.find(path), std::string::npos) << what;
    what = message_of<std::runtime_error>([&] { render_world(world, options, path); });
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
}

TEST_F(RenderTest, BadOptionsThrowNamingTheField) {
  const World world = small_world();
  RenderOptions options = harness_options();
  options.pixels_per_metre = 0.0;
  std::string what = message_of<std::invalid_argument>([&] { render_world(world, options, file("w.png")); });
  EXPECT_NE(what.find("pixels_per_metre"), std::string::npos) << what;
  options.pixels_per_metre = std::nan("");
  what = message_of<std::invalid_argument>([&] { compute_render_layout(world, nullptr, options); });
  EXPECT_NE(what.find("pixels_per_metre"), std::string::npos) << what;
  options = harness_options();
  options.control_period = 0.0;
  what = message_of<std::invalid_argument>([&] { compute_render_layout(world, nullptr, options); });
  EXPECT_NE(what.find("control_period"), std::string::npos) << what;
  // A global path point 300 m away would make a picture tens of thousands of pixels wide.
  options = harness_options();
  options.global_path = {{0.0, 0.0}, {0.0, 300.0}};
  what = message_of<std::invalid_argument>([&] { render_world(world, options, file("huge.png")); });
  EXPECT_NE(what.find("pixels_per_metre"), std::string::npos) << what;
}

// Issue 14: the body and the success circle are the harness's (passed in, no defaults), and walls
// are what the world marks as walls (no BARN frame in the renderer).
TEST_F(RenderTest, BodyGoalCircleAndWallsArePassedIn) {
  World world = small_world();
  RenderOptions options = harness_options();
  EXPECT_EQ(options.body.length, test::shipped_simulation("gazebo").body_geometry.body().envelope().length);
  EXPECT_EQ(options.goal_radius, test::shipped_simulation("gazebo").goal_tolerance);
  options.goal_radius = 2.0;
  const std::string png = file("goal2.png");
  render_world(world, options, png);
  const RenderLayout layout = compute_render_layout(world, nullptr, options);
  const Image img = read_png(png);
  // 1.6 m from the goal: inside a 2 m circle (tinted), outside the 1 m one.
  const Pixel tint = img.at(layout.to_pixel({-2.25, 13.0 - 1.6}));
  EXPECT_FALSE(is_background(tint));
  EXPECT_GT(tint.g, tint.r);
  // The world's kinds decide the walls: marked obstacles, the same cylinders draw as obstacles.
  world.cylinder_kinds.assign(world.cylinders.size(), CylinderKind::obstacle);
  render_world(world, options, png);
  EXPECT_TRUE(close_to(read_png(png).at(layout.to_pixel({-4.425, 6.0})), render_colours::obstacle));
  // Options that never got a body or a goal radius are an error, not the Jackal by default.
  RenderOptions bare;
  std::string what = message_of<std::invalid_argument>([&] { compute_render_layout(world, nullptr, bare); });
  EXPECT_NE(what.find("body.length"), std::string::npos) << what;
  bare.body = options.body;
  what = message_of<std::invalid_argument>([&] { compute_render_layout(world, nullptr, bare); });
  EXPECT_NE(what.find("goal_radius"), std::string::npos) << what;
}

// Issue 14: a cylinder at 1e300 m printed a 300-digit pixel count; an unwritable path was found only
// after the episode had run.
TEST_F(RenderTest, HugeExtentMessageIsShortAndPathsAreCheckedFirst) {
  World world = small_world();
  world.cylinders.push_back({{1e300, 1.0}, 0.075});
  const std::string what = message_of<std::invalid_argument>([&] { render_world(world, harness_options(), file("far.png")); });
  EXPECT_LT(what.size(), 200u) << what;
  EXPECT_NE(what.find("px"), std::string::npos) << what;
  EXPECT_THROW(check_render_path("/nonexistent-dir/x.png"), std::invalid_argument);
  EXPECT_THROW(check_render_path(file("x.jpg")), std::invalid_argument);
  EXPECT_NO_THROW(check_render_path(file("ok.png")));
  EXPECT_FALSE(fs::exists(file("ok.png"))) << "the check must leave nothing behind";
}

TEST_F(RenderTest, NonFinitePointsAreSkipped) {
  World world = small_world();
  world.cylinders.push_back({{std::nan(""), 1.0}, 0.075});
  EpisodeResult result = straight_run(1.0, 1.0, 12.0);
  result.trajectory[10].x = std::numeric_limits<double>::infinity();
  RenderOptions options = harness_options();
  const RenderLayout layout = compute_render_layout(world, &result, options);
  EXPECT_NEAR(layout.map_width, 14.6 * 60.0, 1e-6);
  render_episode(world, result, options, file("nan.png"));
  const Image img = read_png(file("nan.png"));
  EXPECT_EQ(img.width, layout.width);
  EXPECT_TRUE(close_to(img.at(layout.to_pixel({-1.0, 8.0})), render_colours::obstacle));
}

// A real BARN world (plain-text copy) with a run along its reference path, as the benchmark draws it.
TEST_F(RenderTest, BarnWorldEpisode) {
  DDPNAV_REQUIRE_BARN();
  const std::string barn = test::barn_data_dir();
  std::ifstream wf(barn + "/worlds/world_0.txt"), pf(barn + "/paths/path_0.txt");
  ASSERT_TRUE(wf && pf) << "world_0 or path_0 missing under " << barn;
  World world;
  world.name = "barn:0";
  std::string line;
  Vec2 first_obstacle{}, first_wall{};
  bool have_obstacle = false, have_wall = false;
  while (std::getline(wf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Circle c;
    std::string kind;
    in >> c.center.x >> c.center.y >> c.radius >> kind;
    world.cylinders.push_back(c);
    world.cylinder_kinds.push_back(static_cast<CylinderKind>(kind.at(0)));
    if (kind == "O" && !have_obstacle) first_obstacle = c.center, have_obstacle = true;
    if (kind == "C" && !have_wall) first_wall = c.center, have_wall = true;
  }
  while (std::getline(pf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    int row = 0, col = 0;
    Vec2 h;
    in >> row >> col >> h.x >> h.y;
    world.reference_path.push_back(h);
  }
  ASSERT_TRUE(have_obstacle && have_wall);
  ASSERT_GE(world.reference_path.size(), 2u);
  // Drive start -> path -> goal at 1.5 m/s (0.075 m per 0.05 s cycle).
  std::vector<Vec2> route{world.start.position()};
  route.insert(route.end(), world.reference_path.begin(), world.reference_path.end());
  route.push_back(world.goal - Vec2{0.0, 0.8});
  EpisodeResult result;
  result.status = EpisodeStatus::success;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const Vec2 d = route[i + 1] - route[i];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / 0.075)));
    for (int k = 0; k < n; ++k) {
      const Vec2 p = route[i] + d * (static_cast<double>(k) / n);
      result.trajectory.push_back({p.x, p.y, std::atan2(d.y, d.x)});
      result.commands.push_back({1.5, 0.0});
    }
  }
  result.final_pose = result.trajectory.back();
  result.cycles = static_cast<int>(result.trajectory.size());
  result.time = result.sim_time = 0.05 * result.cycles;
  result.optimal_time = 6.1;
  result.score = result.optimal_time / std::clamp(result.time, 2 * result.optimal_time, 8 * result.optimal_time);
  result.plan_ms_median = 1.2;
  result.plan_ms_max = 3.4;
  result.distance_travelled = 0.075 * result.cycles;
  RenderOptions options = harness_options();
  options.title = "synthetic run along the reference path, 1.5 m/s";
  // Rollouts as a DWA would make them: constant (v, w) arcs over 2 s, from two cycles of the run, in
  // the odometry frame (origin at the start, world-aligned axes).
  options.odom_in_world = {world.start.x, world.start.y, 0.0};
  for (int cycle : {60, 120}) {
    RolloutSnapshot snap;
    snap.cycle = cycle;
    const Pose2 at = result.trajectory[cycle];
    snap.pose = {at.x - world.start.x, at.y - world.start.y, at.yaw};
    double best = 1e9;
    for (int iv = 1; iv <= 4; ++iv)
      for (int iw = -6; iw <= 6; ++iw) {
        TrajectorySample sample;
        Pose2 p = snap.pose;
        for (int k = 0; k <= 20; ++k) {
          sample.poses.push_back(p);
          const Vec2 w{p.x + world.start.x, p.y + world.start.y};
          for (const Circle& c : world.cylinders)
            if (distance(w, c.center) < c.radius + 0.25) sample.valid = false;
          p = {p.x + 0.1 * 0.5 * iv * std::cos(p.yaw), p.y + 0.1 * 0.5 * iv * std::sin(p.yaw), p.yaw + 0.1 * 0.5 * iw};
        }
        const Vec2 end{sample.poses.back().x + world.start.x, sample.poses.back().y + world.start.y};
        const double cost = distance(end, world.goal);
        if (sample.valid && cost < best) best = cost, snap.chosen = sample.poses;
        snap.samples.push_back(std::move(sample));
      }
    const Pose2 ahead = result.trajectory[std::min<std::size_t>(cycle + 53, result.trajectory.size() - 1)];
    snap.local_goal = {ahead.x - world.start.x, ahead.y - world.start.y};
    options.rollouts.push_back(std::move(snap));
  }
  const char* keep = std::getenv("DDPNAV_RENDER_OUT");  // set to a folder to look at the picture
  const std::string png = keep ? std::string(keep) + "/barn0.png" : file("barn0.png");
  const auto t0 = std::chrono::steady_clock::now();
  render_episode(world, result, options, png);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ info ] BARN world_0 episode PNG rendered in " << ms << " ms\n";
  const RenderLayout layout = compute_render_layout(world, &result, options);
  const Image img = read_png(png);
  EXPECT_EQ(img.width, layout.width);
  EXPECT_EQ(img.height, layout.height);
  EXPECT_TRUE(close_to(img.at(layout.to_pixel(first_obstacle)), render_colours::obstacle));
  EXPECT_TRUE(close_to(img.at(layout.to_pixel(first_wall)), render_colours::wall));
}

}  // namespace
}  // namespace ddpnav
