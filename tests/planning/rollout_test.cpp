#include "planning/rollout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

using test::jackal_limits;

std::vector<FidelitySchedule> schedules() {
  return {FidelitySchedule::uniform(0.05, 20, 16), FidelitySchedule::decremental(2.0, 20, 1.7, 16),
          FidelitySchedule::decremental(1.8, 20, 1.3, 16), FidelitySchedule::two_level(2.0, 20, 0.6, 16)};
}

TEST(RolloutEngine, StraightRolloutEndsWhereKinematicsSays) {
  // At cruise speed a straight command covers v * T under every schedule.
  const DiffDriveModel model(jackal_limits());
  for (const auto& sched : schedules()) {
    const RolloutEngine engine(model, sched);
    RolloutBatch b;
    b.allocate(8, engine.steps());
    b.set_samples(8);
    b.v_cmd.setConstant(1.5f);
    b.w_cmd.setZero();
    engine.propagate({1.0, -2.0, 0.5, 1.5, 0.0}, b);
    const int last = engine.steps() - 1;
    const double T = sched.horizon();
    for (int s = 0; s < 8; ++s) {
      EXPECT_NEAR(b.x(s, last), 1.0 + 1.5 * T * std::cos(0.5), 1e-4) << sched.kind();
      EXPECT_NEAR(b.y(s, last), -2.0 + 1.5 * T * std::sin(0.5), 1e-4) << sched.kind();
      EXPECT_NEAR(b.yaw(s, last), 0.5, 1e-6);
    }
  }
}

TEST(RolloutEngine, ConstantTurnStaysOnTheArc) {
  // v = 1, w = 1 from cruise: heading w T exactly, the end point on the unit circle up to the
  // integration error (semi-implicit Euler: O(dt)).
  const DiffDriveModel model(jackal_limits());
  for (const auto& sched : schedules()) {
    const RolloutEngine engine(model, sched);
    RolloutBatch b;
    b.allocate(1, engine.steps());
    b.set_samples(1);
    b.v_cmd.setConstant(1.0f);
    b.w_cmd.setConstant(1.0f);
    engine.propagate({0.0, 0.0, 0.0, 1.0, 1.0}, b);
    const int last = engine.steps() - 1;
    const double T = sched.horizon();
    EXPECT_NEAR(b.yaw(0, last), T, 1e-5);
    // Centre of the turn at (0, 1), radius 1.
    const double r = std::hypot(b.x(0, last), b.y(0, last) - 1.0);
    EXPECT_NEAR(r, 1.0, 0.1) << sched.kind();
    EXPECT_NEAR(std::atan2(b.y(0, last) - 1.0, b.x(0, last)), T - std::numbers::pi / 2, 0.1) << sched.kind();
  }
}

TEST(RolloutEngine, AccelerationLimitFromRest) {
  // From rest toward 1 m/s at 20 m/s^2 with 0.0123 s first step (p = 1.7): v = 0.246 after it.
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::decremental(2.0, 20, 1.7, 16));
  RolloutBatch b;
  b.allocate(1, 20);
  b.set_samples(1);
  b.v_cmd.setConstant(1.0f);
  b.w_cmd.setZero();
  engine.propagate({}, b);
  const double dt0 = engine.schedule().step(0).interval;
  EXPECT_NEAR(b.v(0, 0), 20.0 * dt0, 1e-5);
  EXPECT_NEAR(b.x(0, 0), 20.0 * dt0 * dt0, 1e-6);
  EXPECT_NEAR(b.v(0, 19), 1.0, 1e-6);
}

TEST(RolloutEngine, BatchMatchesTheScalarModel) {
  // The vectorised diff-drive path is DiffDriveModel::step, in float: random controls (some
  // outside the limits) under every schedule, including point-mass steps.
  const DiffDriveModel model(jackal_limits());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uv(-1.0, 2.5), uw(-4.0, 4.0);
  for (const auto& sched : schedules()) {
    const RolloutEngine engine(model, sched);
    const int S = 37, K = engine.steps();
    RolloutBatch b;
    b.allocate(64, K);
    b.set_samples(S);
    for (int s = 0; s < S; ++s)
      for (int t = 0; t < K; ++t) {
        b.v_cmd(s, t) = static_cast<float>(uv(rng));
        b.w_cmd(s, t) = static_cast<float>(uw(rng));
      }
    const RolloutStart start{0.3, -0.2, 1.0, 0.4, -0.5};
    engine.propagate(start, b);
    for (int s = 0; s < S; ++s) {
      MotionState st;
      st.x = start.x;
      st.y = start.y;
      st.yaw = start.yaw;
      st.v = start.v;
      st.w = start.w;
      for (int t = 0; t < K; ++t) {
        model.step(st, {b.v_cmd(s, t), b.w_cmd(s, t)}, sched.step(t).interval, sched.step(t).full_dynamics);
        ASSERT_NEAR(b.x(s, t), st.x, 2e-4) << sched.kind() << " s=" << s << " t=" << t;
        ASSERT_NEAR(b.y(s, t), st.y, 2e-4);
        ASSERT_NEAR(b.yaw(s, t), st.yaw, 2e-5);
        ASSERT_NEAR(b.v(s, t), st.v, 1e-5);
        ASSERT_NEAR(b.w(s, t), st.w, 1e-5);
        ASSERT_NEAR(b.cos_yaw(s, t), std::cos(st.yaw), 1e-5);
      }
    }
  }
}

TEST(RolloutEngine, GenericModelPathForCarLikeRobots) {
  BicycleLimits bl;
  const BicycleModel model(bl);
  const RolloutEngine engine(model, FidelitySchedule::decremental(2.0, 20, 1.7, 16));
  RolloutBatch b;
  b.allocate(4, 20);
  b.set_samples(4);
  b.v_cmd.setConstant(1.0f);
  b.w_cmd.setConstant(0.2f);  // steering angle target
  engine.propagate({0.0, 0.0, 0.0, 1.0, 0.0}, b);
  MotionState st;
  st.v = 1.0;
  for (int t = 0; t < 20; ++t) model.step(st, {1.0, 0.2}, engine.schedule().step(t).interval, true);
  EXPECT_NEAR(b.x(2, 19), st.x, 1e-5);
  EXPECT_NEAR(b.yaw(2, 19), st.yaw, 1e-5);
  EXPECT_GT(b.yaw(2, 19), 0.3);  // it turned left
}

TEST(RolloutEngine, DecrementalScheduleChecksFewerPoints) {
  // Same horizon, same obstacles: the decremental schedule spends fewer field lookups.
  test::Scene scene;
  for (int i = 0; i < 6; ++i) scene.add_circle({1.0 + 0.5 * i, (i % 2 ? 0.6 : -0.6)}, 0.075);
  scene.build();
  const DiffDriveModel model(jackal_limits());
  CollisionCheckConfig cfg = test::test_collision_config();
  cfg.exact_check_distance = 10.0;
  const FootprintCollisionChecker checker({0.508, 0.430}, 16, cfg);
  std::int64_t queries[2];
  int i = 0;
  for (const auto& sched : {FidelitySchedule::uniform(0.1, 20, 16), FidelitySchedule::decremental(2.0, 20, 1.7, 16)}) {
    const RolloutEngine engine(model, sched);
    RolloutBatch b;
    b.allocate(50, 20);
    b.set_samples(50);
    for (int s = 0; s < 50; ++s) {
      b.v_cmd.row(s).setConstant(0.5f);
      b.w_cmd.row(s).setConstant(-1.0f + 0.04f * s);
    }
    engine.propagate({0.0, 0.0, 0.0, 0.5, 0.0}, b);
    queries[i++] = engine.check_collisions(checker, scene.field, {0.0, 0.0, 0.0, 0.5, 0.0}, b).field_queries;
  }
  EXPECT_LT(queries[1], queries[0]);
}

TEST(RolloutEngine, CostmapCheckFlagsCentreInInscribedZone) {
  test::Scene scene;
  scene.add_segment({1.0, -2.0}, {1.0, 2.0});
  scene.build();
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::uniform(0.05, 20, 0));
  const FootprintCollisionChecker checker({0.508, 0.430}, 8, test::test_collision_config());
  RolloutBatch b;
  b.allocate(2, 20);
  b.set_samples(2);
  b.v_cmd.row(0).setConstant(1.0f);  // reaches x = 1.0: the wall
  b.v_cmd.row(1).setConstant(0.5f);  // stops at x = 0.5: 0.5 m from it, free
  b.w_cmd.setZero();
  engine.propagate({0.0, 0.0, 0.0, 0.0, 0.0}, b);
  engine.check_costmap(scene.costmap, checker, RollingCostmap::kLethal, {}, b);
  EXPECT_FALSE(b.valid(0));
  EXPECT_TRUE(b.valid(1));
  // The centre enters the inscribed zone (0.22 m) within a cell of x = 0.78.
  const int t = b.first_invalid[0];
  EXPECT_NEAR(b.x(0, t), 0.78, 0.06);
}

TEST(RolloutEngine, CostmapCheckLetsARobotInACollidingCellDriveOut) {
  // The start is 0.1 m from a wall (inside the 0.22 m inscribed zone): backing away is allowed,
  // staying inside is not once the escape time (0.5 s) is over, and driving on through the wall
  // (the centre on an obstacle cell) never is.
  test::Scene scene;
  scene.add_segment({0.1, -2.0}, {0.1, 2.0});
  scene.build();
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::uniform(0.05, 20, 0));
  const FootprintCollisionChecker checker({0.508, 0.430}, 8, test::test_collision_config());
  RolloutBatch b;
  b.allocate(3, 20);
  b.set_samples(3);
  b.v_cmd.row(0).setConstant(-0.5f);  // backs away from the wall
  b.v_cmd.row(1).setConstant(0.0f);   // stays
  b.v_cmd.row(2).setConstant(1.0f);   // drives on through it
  b.w_cmd.setZero();
  engine.propagate({}, b);
  engine.check_costmap(scene.costmap, checker, RollingCostmap::kLethal, {}, b, 0.5);
  EXPECT_TRUE(b.valid(0));
  EXPECT_FALSE(b.valid(1));
  EXPECT_NEAR(engine.schedule().step(b.first_invalid[1]).end_time(), 0.55, 1e-9);
  EXPECT_FALSE(b.valid(2));
  EXPECT_LT(b.first_invalid[2], 5);
}

TEST(RolloutEngine, CostmapEscapeDepthRejectsForgivenStatesThatComeCloser) {
  // The bumper is 1.6 cm from a wall, so footprint points lie on its cells at the start. Within a
  // 0.5 s escape window a sample that first nudges forward and then backs out clears the cells in
  // time and is forgiven; with the depth rule (exact clearance to the scan points) its forward
  // states come closer than the start and it is rejected. Backing straight out passes both ways;
  // standing still never clears and fails both ways.
  test::Scene scene;
  scene.add_segment({0.27, -1.0}, {0.27, 1.0}, 0.01);
  scene.build();
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::uniform(0.05, 20, 8));
  const RectangleFootprint body{0.508, 0.430};
  const FootprintCollisionChecker checker(body, 8, test::test_collision_config());
  RolloutBatch b;
  b.allocate(3, 20);
  b.set_samples(3);
  b.v_cmd.row(0).setConstant(-0.5f);            // backs out
  b.v_cmd.row(1).setConstant(-0.5f);
  b.v_cmd.row(1).head(3).setConstant(0.1f);     // nudges forward first
  b.v_cmd.row(2).setZero();                     // stands
  b.w_cmd.setZero();
  const RolloutStart start{};
  engine.propagate(start, b);
  const auto stats = engine.check_costmap(scene.costmap, checker, RollingCostmap::kLethal, start, b, 0.5);
  ASSERT_EQ(stats.start_clearance, 0.0) << "the start must hit for this test";
  EXPECT_TRUE(b.valid(0));
  EXPECT_TRUE(b.valid(1));
  EXPECT_FALSE(b.valid(2));

  CostmapEscapeDepth depth;
  depth.points = scene.points.data();
  depth.count = static_cast<int>(scene.points.size());
  depth.footprint = body;
  depth.start_clearance = depth.clearance(0.0, 0.0, 1.0, 0.0);
  EXPECT_NEAR(depth.start_clearance, 0.27 - 0.254, 0.011);
  engine.check_costmap(scene.costmap, checker, RollingCostmap::kLethal, start, b, 0.5, &depth);
  EXPECT_TRUE(b.valid(0));
  EXPECT_FALSE(b.valid(1));
  EXPECT_EQ(b.first_invalid[1], 0);
  EXPECT_FALSE(b.valid(2));
}

TEST(CostmapEscapeDepth, ClearanceIsTheRectanglesSignedDistance) {
  const Vec2 pts[] = {{1.0, 0.0}, {0.0, 0.5}, {0.1, 0.05}};
  CostmapEscapeDepth depth;
  depth.footprint = {0.508, 0.430};
  depth.points = pts;
  depth.count = 2;
  EXPECT_NEAR(depth.clearance(0.0, 0.0, 1.0, 0.0), 0.5 - 0.215, 1e-12);  // the side point is nearer
  EXPECT_NEAR(depth.clearance(0.0, 0.0, 0.0, 1.0), 0.5 - 0.254, 1e-12);  // turned 90 degrees
  depth.count = 3;  // a point inside the body: minus its depth to the nearest side
  EXPECT_NEAR(depth.clearance(0.0, 0.0, 1.0, 0.0), -(0.254 - 0.1), 1e-12);
  depth.count = 0;
  EXPECT_TRUE(std::isinf(depth.clearance(0.0, 0.0, 1.0, 0.0)));
}

TEST(CostmapEscapeDepth, ComesCloserThanDecidesAsTheClearanceComparison) {
  // The early-exit test the stuck escape uses must give clearance() < limit for every pose and
  // limit, including limits at the clearance itself and one ulp either side (where the skipped
  // hypot would matter) and limits of either sign.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-0.8, 0.8), angle(-3.2, 3.2), offset(-0.3, 0.3);
  std::vector<Vec2> pts(60);
  CostmapEscapeDepth depth;
  depth.footprint = {0.508, 0.430};
  int closer = 0, compared = 0;
  for (int round = 0; round < 2000; ++round) {
    for (auto& p : pts) p = {coord(rng), coord(rng)};
    depth.points = pts.data();
    depth.count = static_cast<int>(round % 61);
    const double yaw = angle(rng), x = 0.3 * coord(rng), y = 0.3 * coord(rng);
    const double c = std::cos(yaw), sn = std::sin(yaw);
    const double exact = depth.clearance(x, y, c, sn);
    const double base = std::isfinite(exact) ? exact : 0.1;
    for (const double limit : {base, std::nextafter(base, 1.0), std::nextafter(base, -1.0), base + offset(rng),
                               -base, 0.0, -0.0, 1e-300, 5.0}) {
      const bool want = exact < limit;
      ASSERT_EQ(depth.comes_closer_than(x, y, c, sn, limit), want) << round << " " << limit;
      closer += want;
      ++compared;
    }
  }
  EXPECT_GT(closer, compared / 5);  // both answers are well represented
  EXPECT_LT(closer, compared - compared / 5);
}

TEST(RolloutEngine, CostmapCheckSkipsFootprintPointsOnlyWhereNoneCanHit) {
  // check_costmap leaves out the footprint points of states whose centre is far from every
  // obstacle point; that must never change a verdict. Random rollouts through a random cylinder
  // field, against a brute-force check of every point at every state, for several thresholds.
  test::Scene scene;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-3.0, 3.0), radius(0.05, 0.3);
  for (int i = 0; i < 25; ++i) {
    const Vec2 c{coord(rng), coord(rng)};
    if (c.norm() < 0.9) continue;  // the start stays clear
    scene.add_circle(c, radius(rng));
  }
  scene.build();
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::decremental(2.0, 20, 1.7, 16));
  const FootprintCollisionChecker checker({0.508, 0.430}, 16, test::test_collision_config());
  constexpr int kSamples = 400;
  RolloutBatch b;
  b.allocate(kSamples, engine.steps());
  b.set_samples(kSamples);
  std::uniform_real_distribution<float> v(0.0f, 2.0f), w(-2.0f, 2.0f);
  for (int s = 0; s < kSamples; ++s) {
    b.v_cmd.row(s).setConstant(v(rng));
    b.w_cmd.row(s).setConstant(w(rng));
  }
  engine.propagate({0.0, 0.0, 0.3, 1.0, 0.0}, b);
  int collided = 0;
  for (const std::uint8_t threshold : {RollingCostmap::kLethal, RollingCostmap::kInscribed, std::uint8_t{120}}) {
    engine.check_costmap(scene.costmap, checker, threshold, {0.0, 0.0, 0.3, 1.0, 0.0}, b, 0.0);
    for (int s = 0; s < kSamples; ++s) {
      int expected = -1;
      for (int t = 0; t < engine.steps() && expected < 0; ++t) {
        const double x = b.x(s, t), y = b.y(s, t), c = b.cos_yaw(s, t), sn = b.sin_yaw(s, t);
        bool hit = scene.costmap.in_collision({x, y});
        const int k = std::min(engine.schedule().step(t).collision_points, checker.footprint_points());
        for (int i = 0; i < k && !hit; ++i) {
          const Vec2 p = checker.points()[static_cast<std::size_t>(i)];
          hit = scene.costmap.cost({x + c * p.x - sn * p.y, y + sn * p.x + c * p.y}) >= threshold;
        }
        if (hit) expected = t;
      }
      EXPECT_EQ(b.first_invalid[s], expected) << "sample " << s << ", threshold " << int{threshold};
      collided += expected >= 0;
    }
  }
  EXPECT_GT(collided, kSamples / 4);  // the field is cluttered enough to test something
  EXPECT_LT(collided, 3 * kSamples);
}

TEST(RolloutBatch, RejectsBadSizes) {
  RolloutBatch b;
  EXPECT_THROW(b.allocate(0, 5), std::invalid_argument);
  b.allocate(4, 5);
  EXPECT_THROW(b.set_samples(5), std::invalid_argument);
  const DiffDriveModel model(jackal_limits());
  const RolloutEngine engine(model, FidelitySchedule::uniform(0.05, 6, 16));
  b.set_samples(4);
  EXPECT_THROW(engine.propagate({}, b), std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav
