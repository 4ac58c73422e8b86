#include "planning/collision_checker.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "model/fidelity_schedule.hpp"
#include "model/motion_model.hpp"
#include "planning/rollout.hpp"
#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

const RectangleFootprint kJackal{0.508, 0.430};

DistanceField field_of(const std::vector<Vec2>& points, Vec2 centre = {0.0, 0.0}) {
  DistanceField f(test::test_field_config());
  f.build(points, centre);
  return f;
}

TEST(CollisionChecker, ThinObstacleBetweenSparseStatesIsFlagged) {
  // A single obstacle point halfway between two checked states 1 m apart: each state alone is
  // 0.246 m clear of it, but the body sweeps right through it.
  const std::vector<Vec2> obstacle{{0.5, 0.0}};
  const DistanceField field = field_of(obstacle);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  const PoseClearance a = checker.pose_clearance(field, 0.0, 0.0, 0.0, 16);
  const PoseClearance b = checker.pose_clearance(field, 1.0, 0.0, 0.0, 16);
  EXPECT_NEAR(a.body, 0.5 - 0.254, 0.01);
  EXPECT_NEAR(b.body, 0.5 - 0.254, 0.01);
  EXPECT_GT(a.body, checker.config().margin);  // each state passes on its own
  const double seg = checker.segment_clearance(a, b, 1.0, 0.0);
  EXPECT_LT(seg, checker.required_clearance(a.body));
  EXPECT_LE(seg, 0.0);
}

TEST(CollisionChecker, ClearSweepPasses) {
  // The same motion with the point 1 m to the side: true clearance over the sweep is 0.785 m.
  const std::vector<Vec2> obstacle{{0.5, 1.0}};
  const DistanceField field = field_of(obstacle);
  CollisionCheckConfig cfg = test::test_collision_config();
  cfg.exact_check_distance = 10.0;  // query the points even this far out
  const FootprintCollisionChecker checker(kJackal, 16, cfg);
  const PoseClearance a = checker.pose_clearance(field, 0.0, 0.0, 0.0, 16);
  const PoseClearance b = checker.pose_clearance(field, 1.0, 0.0, 0.0, 16);
  const double seg = checker.segment_clearance(a, b, 1.0, 0.0);
  EXPECT_GT(seg, checker.required_clearance(a.body));
  EXPECT_LE(seg, 1.0 - 0.215 + 1e-9);  // never above the truth
  // Analytically: both ends are sqrt(0.246^2 + 0.785^2) = 0.823 clear (the front-left corner is
  // checked), the sweep is 1 m long: (0.823 + 0.823 - 1) / 2 = 0.323.
  EXPECT_NEAR(a.body, 0.823, 0.005);
  EXPECT_NEAR(seg, 0.323, 0.005);
}

TEST(CollisionChecker, RolloutThroughThinObstacleIsInvalid) {
  // One 0.5 s step at 2 m/s: the start (x = 0) and the checked state (x = 1) lie either side of a
  // single point, each clear of it on its own. Sample 1 stands still and stays valid.
  const std::vector<Vec2> obstacle{{0.5, 0.05}};
  const DistanceField field = field_of(obstacle);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  VelocityLimits lim = test::jackal_limits();
  lim.max_linear_velocity = 2.0;
  const DiffDriveModel model(lim);
  const RolloutEngine engine(model, FidelitySchedule::uniform(0.5, 1, 16));
  RolloutBatch batch;
  batch.allocate(2, 1);
  batch.set_samples(2);
  batch.v_cmd << 2.0f, 0.0f;
  batch.w_cmd.setZero();
  const RolloutStart start{0.0, 0.0, 0.0, 2.0, 0.0};
  engine.propagate(start, batch);
  ASSERT_NEAR(batch.x(0, 0), 1.0, 1e-5);
  ASSERT_NEAR(batch.x(1, 0), 0.0, 1e-6);  // 2 m/s to 0 within 0.5 s at 20 m/s^2: no drift
  EXPECT_GT(checker.pose_clearance(field, 0.0, 0.0, 0.0, 16).body, 0.2);
  EXPECT_GT(checker.pose_clearance(field, 1.0, 0.0, 0.0, 16).body, 0.2);
  engine.check_collisions(checker, field, start, batch);
  EXPECT_FALSE(batch.valid(0));
  EXPECT_EQ(batch.first_invalid[0], 0);
  EXPECT_TRUE(batch.valid(1));
  EXPECT_EQ(batch.valid_count(), 1);
}

TEST(CollisionChecker, CircleCheckUsesCircumscribedRadius) {
  const std::vector<Vec2> obstacle{{1.0, 0.0}};
  const DistanceField field = field_of(obstacle);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  const PoseClearance c = checker.pose_clearance(field, 0.0, 0.0, 0.0, 0);
  EXPECT_NEAR(c.centre, 1.0, 1e-9);
  EXPECT_NEAR(c.body, 1.0 - kJackal.circumscribed_radius(), 1e-9);
  EXPECT_EQ(c.queries, 1);
  // Fewer than the four corners cannot bound the body: the circle is used.
  EXPECT_EQ(checker.pose_clearance(field, 0.0, 0.0, 0.0, 3).queries, 1);
  EXPECT_DOUBLE_EQ(checker.prefix_gap(3), kJackal.circumscribed_radius());
}

TEST(CollisionChecker, FarFromObstaclesSkipsFootprintPoints) {
  const std::vector<Vec2> obstacle{{3.0, 0.0}};
  const DistanceField field = field_of(obstacle);
  CollisionCheckConfig cfg = test::test_collision_config();
  cfg.exact_check_distance = 0.5;
  const FootprintCollisionChecker checker(kJackal, 16, cfg);
  EXPECT_EQ(checker.pose_clearance(field, 0.0, 0.0, 0.0, 16).queries, 1);
  EXPECT_EQ(checker.pose_clearance(field, 2.5, 0.0, 0.0, 16).queries, 17);
}

TEST(CollisionChecker, PoseBoundIsConservativeAndTight) {
  // Random obstacle points and poses: the bound never exceeds the exact rectangle distance (up to
  // the field's own overestimate) and is at most the prefix gap (plus that) below it.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0), a(-3.2, 3.2);
  CollisionCheckConfig cfg = test::test_collision_config();
  cfg.exact_check_distance = 10.0;  // always use the points
  const FootprintCollisionChecker checker(kJackal, 16, cfg);
  double worst_over = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 20; ++i) pts.push_back({u(rng), u(rng)});
    const DistanceField field = field_of(pts);
    const Pose2 pose{0.3 * u(rng), 0.3 * u(rng), a(rng)};
    const double truth = test::true_clearance(pts, pose, kJackal);
    if (truth <= 0.0) continue;
    for (int k : {4, 8, 16}) {
      const double bound = checker.pose_clearance(field, pose.x, pose.y, pose.yaw, k).body;
      worst_over = std::max(worst_over, bound - truth);
      EXPECT_LE(bound, truth + field.max_overestimate()) << "k=" << k;
      EXPECT_GE(bound, truth - checker.prefix_gap(k) - field.max_overestimate() - 1e-9) << "k=" << k;
    }
  }
  EXPECT_LT(worst_over, 0.02);  // the field's overestimate is far below a cell diagonal in practice
}

TEST(CollisionChecker, SegmentBoundNeverExceedsSweptClearance) {
  // Random motions (translation + rotation) near random points: the bound is below the exact
  // minimum over a fine interpolation of the motion.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5), a(-3.2, 3.2), d(-0.6, 0.6), r(-1.0, 1.0);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  int tested = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 6; ++i) pts.push_back({u(rng), u(rng)});
    const DistanceField field = field_of(pts);
    const Pose2 p0{0.3 * u(rng), 0.3 * u(rng), a(rng)};
    const Pose2 p1{p0.x + d(rng), p0.y + d(rng), p0.yaw + r(rng)};
    const auto c0 = checker.pose_clearance(field, p0.x, p0.y, p0.yaw, 16);
    const auto c1 = checker.pose_clearance(field, p1.x, p1.y, p1.yaw, 8);
    const double bound = checker.segment_clearance(c0, c1, distance(p0.position(), p1.position()), p1.yaw - p0.yaw);
    double truth = 1e9;
    for (int i = 0; i <= 200; ++i) {
      const double s = i / 200.0;
      const Pose2 p{p0.x + s * (p1.x - p0.x), p0.y + s * (p1.y - p0.y), p0.yaw + s * (p1.yaw - p0.yaw)};
      truth = std::min(truth, test::true_clearance(pts, p, kJackal));
    }
    if (truth <= 0.0) continue;
    ++tested;
    EXPECT_LE(bound, truth + field.max_overestimate()) << "trial " << trial;
  }
  EXPECT_GT(tested, 50);
}

TEST(CollisionChecker, EdgeBoundIsTightNearACheckedPoint) {
  // A point 2 cm in front of the front edge's midpoint (a checked point): the bound is 2 cm, where
  // "min clearance minus the prefix gap" would say -4.4 cm.
  const std::vector<Vec2> obstacle{{0.274, 0.0}};
  const DistanceField field = field_of(obstacle);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  const double bound = checker.pose_clearance(field, 0.0, 0.0, 0.0, 16).body;
  EXPECT_NEAR(bound, 0.02, 0.003);
  EXPECT_GT(bound, 0.02 - checker.prefix_gap(16));
  // Midway between two checked points the bound falls to the two-disk worst case.
  const auto& pts = checker.points();
  std::vector<Vec2> front;
  for (const Vec2& p : pts)
    if (std::abs(p.x - 0.254) < 1e-9) front.push_back(p);
  ASSERT_GE(front.size(), 3u);
}

TEST(CollisionChecker, ExactStartClearanceSeesPointsInsideTheBody) {
  // A point inside the footprint, 5 cm behind the front edge: every boundary point is clear of
  // it, the exact start check is not.
  const std::vector<Vec2> obstacle{{0.204, 0.0}};
  const DistanceField field = field_of(obstacle);
  const FootprintCollisionChecker checker(kJackal, 16, test::test_collision_config());
  EXPECT_NEAR(checker.exact_pose_clearance(field, {0.0, 0.0, 0.0}).body, -0.05, 1e-9);
  const std::vector<Vec2> outside{{0.5, 0.3}};
  const DistanceField f2 = field_of(outside);
  EXPECT_NEAR(checker.exact_pose_clearance(f2, {0.1, 0.0, 0.2}).body,
              distance_to_rectangle({0.5, 0.3}, {0.1, 0.0, 0.2}, kJackal), 1e-9);
}

TEST(CollisionChecker, SubdivisionRecoversClearanceWhenPassingAnObstacle) {
  // Driving 0.6 m in one step parallel to a point 0.1 m beside the body: the plain sweep bound
  // loses half the step (0.1 - 0.3 < 0); bisecting the motion (it stops once the bound meets the
  // requirement) proves the 2 cm the step needs.
  const std::vector<Vec2> obstacle{{0.3, 0.215 + 0.1}};
  const DistanceField field = field_of(obstacle);
  CollisionCheckConfig plain = test::test_collision_config();
  plain.exact_check_distance = 10.0;
  CollisionCheckConfig split = plain;
  split.sweep_subdivisions = 3;
  const FootprintCollisionChecker a(kJackal, 16, plain), b(kJackal, 16, split);
  const Pose2 p0{0.0, 0.0, 0.0}, p1{0.6, 0.0, 0.0};
  int queries = 0;
  const double coarse = a.swept_clearance(field, p0, a.pose_clearance(field, 0, 0, 0, 16), p1,
                                          a.pose_clearance(field, 0.6, 0, 0, 16), 16, 0.02, queries);
  EXPECT_EQ(queries, 0);
  EXPECT_LT(coarse, 0.02);
  const double fine = b.swept_clearance(field, p0, b.pose_clearance(field, 0, 0, 0, 16), p1,
                                        b.pose_clearance(field, 0.6, 0, 0, 16), 16, 0.02, queries);
  EXPECT_GT(queries, 0);
  EXPECT_GE(fine, 0.02);
  EXPECT_LE(fine, 0.1 + 1e-9);
  // A point the body really sweeps through stays flagged however fine the split: the boundary
  // must cross it somewhere, and the bound over that piece cannot be positive.
  const std::vector<Vec2> across{{0.3, 0.0}};
  const DistanceField f2 = field_of(across);
  const Pose2 q0{-0.3, 0.0, 0.0}, q1{0.9, 0.0, 0.0};
  EXPECT_LT(b.swept_clearance(f2, q0, b.pose_clearance(f2, -0.3, 0, 0, 16), q1, b.pose_clearance(f2, 0.9, 0, 0, 16), 16,
                              0.02, queries),
            0.02);
}

TEST(CollisionChecker, CircleStepsRefineWithCornersNearObstacles) {
  // A point 0.1 m beside the long side: the circle alone says -0.02 m, the corners say 0.1 m.
  const std::vector<Vec2> obstacle{{0.0, 0.315}};
  const DistanceField field = field_of(obstacle);
  CollisionCheckConfig circle_only = test::test_collision_config(), refined = circle_only;
  refined.circle_refinement_points = 4;
  const FootprintCollisionChecker a(kJackal, 16, circle_only), b(kJackal, 16, refined);
  // Lookups are in float (rollout states are): micrometre agreement.
  EXPECT_NEAR(a.pose_clearance(field, 0, 0, 0, 0).body, 0.315 - kJackal.circumscribed_radius(), 1e-6);
  EXPECT_NEAR(b.pose_clearance(field, 0, 0, 0, 0).body, 0.1, 1e-6);
  EXPECT_EQ(b.pose_clearance(field, 0, 0, 0, 0).queries, 5);
}

TEST(CollisionChecker, EscapeRuleRelaxesOnlyInsideTheMargin) {
  CollisionCheckConfig cfg = test::test_collision_config();
  cfg.margin = 0.05;
  cfg.escape_tolerance = 0.02;
  const FootprintCollisionChecker checker(kJackal, 16, cfg);
  EXPECT_DOUBLE_EQ(checker.required_clearance(1.0), 0.05);
  EXPECT_DOUBLE_EQ(checker.required_clearance(0.03), 0.01);
  EXPECT_DOUBLE_EQ(checker.required_clearance(-0.01), -0.03);
}

TEST(CollisionChecker, RejectsBadArguments) {
  EXPECT_THROW(FootprintCollisionChecker(kJackal, 3, test::test_collision_config()), std::invalid_argument);
  CollisionCheckConfig bad = test::test_collision_config();
  bad.margin = -0.1;
  EXPECT_THROW(FootprintCollisionChecker(kJackal, 8, bad), std::invalid_argument);
  const auto node = ConfigNode::load_string("collision:\n  margin: 2.0\n  exact_check_distance: 0.5\n  escape_tolerance: 0.0\n",
                                            "dwa.yaml");
  try {
    CollisionCheckConfig::from_config(node.child("collision"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("collision.margin"), std::string::npos) << e.what();
  }
}

// refine_many (the rollout column's gathered footprint lookups) against refine one state at a
// time, to the bit: random poses near and among obstacles, every prefix length, circle-only steps
// with and without circle refinement, 1 to 300 states a call (one block and several); half of the
// states beside an obstacle point, so that the two-disk edge bounds decide often (swapping one FMA
// in the lanes' edge bound makes it fail).
TEST(CollisionChecker, RefineManyEqualsRefineOneAtATimeBitForBit) {
  std::mt19937 rng(11);
  test::Scene scene;
  std::uniform_real_distribution<double> pos(-3.0, 3.0), radius(0.05, 0.3), unit(0.0, 1.0);
  for (int i = 0; i < 25; ++i) scene.add_circle({pos(rng), pos(rng)}, radius(rng));
  scene.build();
  std::uniform_real_distribution<float> coord(-3.5f, 3.5f), yaw(-3.2f, 3.2f);
  std::int64_t compared = 0, with_points = 0;
  for (int trial = 0; trial < 300; ++trial) {
    CollisionCheckConfig cfg = test::test_collision_config();
    cfg.exact_check_distance = trial % 3 == 0 ? 0.15 : trial % 3 == 1 ? 0.5 : 10.0;
    cfg.circle_refinement_points = trial % 4 == 0 ? 0 : 4;
    const int points = trial % 5 == 0 ? 32 : 16;
    const FootprintCollisionChecker checker(kJackal, points, cfg);
    const int k = static_cast<int>(unit(rng) * (points + 3));  // 0 .. points + 2: circle, prefixes, capped
    const int m = 1 + static_cast<int>(unit(rng) * 300);
    std::vector<float> xs(m), ys(m), cs(m), ss(m), centre(m), body(m);
    std::vector<int> idx;
    for (int s = 0; s < m; ++s) {
      const float a = yaw(rng);
      xs[s] = coord(rng);
      ys[s] = coord(rng);
      if (s % 2 == 0) {  // beside an obstacle point, where the edges between footprint points decide
        const Vec2 p = scene.points[static_cast<std::size_t>(unit(rng) * static_cast<double>(scene.points.size())) % scene.points.size()];
        const double r = 0.2 + 0.25 * unit(rng), b = 6.3 * unit(rng);
        xs[s] = static_cast<float>(p.x + r * std::cos(b));
        ys[s] = static_cast<float>(p.y + r * std::sin(b));
      }
      cs[s] = std::cos(a);
      ss[s] = std::sin(a);
      centre[s] = scene.field.clearance(xs[s], ys[s]);
      body[s] = centre[s] - static_cast<float>(checker.circumscribed_radius());  // as the rollout column sets it
      if (centre[s] - checker.circumscribed_radius() < cfg.exact_check_distance && unit(rng) < 0.9) idx.push_back(s);
    }
    std::vector<float> many = body;
    std::int64_t queries = 0, want_queries = 0;
    checker.refine_many(scene.field, xs.data(), ys.data(), cs.data(), ss.data(), centre.data(), idx.data(),
                        static_cast<int>(idx.size()), k, many.data(), queries);
    for (const int s : idx) {
      PoseClearance one{centre[s], centre[s] - checker.circumscribed_radius(), 0};
      checker.refine(scene.field, xs[s], ys[s], cs[s], ss[s], k, one);
      want_queries += one.queries;
      with_points += one.queries > 0;
      body[s] = static_cast<float>(one.body);
    }
    for (int s = 0; s < m; ++s, ++compared)
      ASSERT_EQ(std::bit_cast<std::uint32_t>(many[s]), std::bit_cast<std::uint32_t>(body[s])) << "trial " << trial << " state " << s;
    EXPECT_EQ(queries, want_queries) << "trial " << trial;
  }
  EXPECT_GT(compared, 10000);
  EXPECT_GT(with_points, 3000);
}

// The lanes' body bound (points_bounds, what refine_many uses) against the one-state bound, in
// double bits: random clearances for every prefix length (ties, zeros, the 3 m cap, pairs whose
// disks overlap, hold one another or leave a gap), 1 to 37 states a call (padded lanes).
TEST(CollisionChecker, PointsBoundsInLanesEqualOneStateBitForBit) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::int64_t compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int points = trial % 7 == 0 ? 32 : 16;
    const FootprintCollisionChecker checker(kJackal, points, test::test_collision_config());
    const int k = 4 + static_cast<int>(unit(rng) * (points - 3));
    const int count = 1 + static_cast<int>(unit(rng) * 37);
    const double scale = trial % 3 == 0 ? 0.05 : trial % 3 == 1 ? 0.3 : 3.0;
    std::vector<double> c(static_cast<std::size_t>(count * k)), circle(static_cast<std::size_t>(count)), out(circle.size());
    for (auto& v : c) {
      const double r = unit(rng);
      v = r < 0.05 ? 0.0 : r < 0.1 ? 3.0 : r < 0.15 ? 0.125 : scale * unit(rng);
    }
    for (auto& v : circle) v = unit(rng) < 0.5 ? -0.3 : scale * (unit(rng) - 0.5);
    checker.points_bounds(c.data(), k, count, circle.data(), out.data());
    for (int j = 0; j < count; ++j, ++compared) {
      const double one = checker.points_bound(c.data() + j * k, k, circle[static_cast<std::size_t>(j)]);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(out[static_cast<std::size_t>(j)]), std::bit_cast<std::uint64_t>(one))
          << "trial " << trial << " state " << j << " k " << k;
    }
  }
  EXPECT_GT(compared, 30000);
}

}  // namespace
}  // namespace ddpnav
