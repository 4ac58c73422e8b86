// The batched (column-by-column, gathered, vectorised where the build has AVX2) collision pass
// against a plain one-sample-at-a-time reference written from the checker's public bounds, on
// random scenes and random control batches. Agreement is to float rounding: a state whose bound
// is within a micrometre of the required clearance may fall either way.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "planning/rollout.hpp"
#include "planning_test_util.hpp"

namespace ddpnav {
namespace {

constexpr double kTolerance = 1e-4;  // m: float rounding of a bound, with room for FMA contraction

test::Scene random_scene(std::mt19937& rng) {
  test::Scene scene;
  std::uniform_real_distribution<double> pos(-1.0, 5.0), side(-2.5, 2.5), radius(0.05, 0.3);
  for (int i = 0; i < 14; ++i) scene.add_circle({pos(rng), side(rng)}, radius(rng));
  scene.add_segment({-2.0, 2.8}, {6.0, 2.8});
  scene.build();
  return scene;
}

struct Reference {
  std::vector<int> first_invalid;
  std::vector<std::vector<double>> clearance;  // [sample][step], NaN where not checked
};

// One sample at a time, exactly the rule RolloutEngine::check_collisions documents.
Reference reference_check(const RolloutEngine& engine, const FootprintCollisionChecker& checker, const DistanceField& field,
                          const RolloutStart& start, const RolloutBatch& b) {
  const PoseClearance at_start = checker.exact_pose_clearance(field, {start.x, start.y, start.yaw});
  const double required = checker.required_clearance(at_start.body);
  Reference r;
  r.first_invalid.assign(static_cast<std::size_t>(b.samples()), -1);
  r.clearance.assign(static_cast<std::size_t>(b.samples()),
                     std::vector<double>(static_cast<std::size_t>(engine.steps()), std::numeric_limits<double>::quiet_NaN()));
  for (int s = 0; s < b.samples(); ++s) {
    PoseClearance before{static_cast<float>(at_start.centre), static_cast<float>(at_start.body), 0};
    Pose2 pa{start.x, start.y, start.yaw};
    for (int t = 0; t < engine.steps(); ++t) {
      const int k = engine.schedule().step(t).collision_points;
      const PoseClearance here = checker.pose_clearance_cs(field, b.x(s, t), b.y(s, t), b.cos_yaw(s, t), b.sin_yaw(s, t), k);
      const Pose2 pb{b.x(s, t), b.y(s, t), b.yaw(s, t)};
      const double tr = std::hypot(static_cast<float>(pb.x - pa.x), static_cast<float>(pb.y - pa.y));
      double seg = checker.segment_clearance(before, here, tr, std::abs(static_cast<float>(pb.yaw - pa.yaw)));
      if (seg < required && checker.config().sweep_subdivisions > 0 && before.body >= required && here.body >= required) {
        int queries = 0;
        seg = checker.swept_clearance(field, pa, before, pb, here, std::max(k, 4), required, queries);
      }
      r.clearance[static_cast<std::size_t>(s)][static_cast<std::size_t>(t)] = seg;
      if (seg < required) {
        r.first_invalid[static_cast<std::size_t>(s)] = t;
        break;
      }
      before = {static_cast<float>(here.centre), static_cast<float>(here.body), 0};
      pa = pb;
    }
  }
  return r;
}

TEST(DistanceFieldLookups, BatchedEqualsOneAtATime) {
  std::mt19937 rng(7);
  const test::Scene scene = random_scene(rng);
  // Inside, near and outside the field (it spans +-6 m), plus values no cell index can hold.
  std::uniform_real_distribution<float> u(-8.0f, 8.0f);
  std::vector<float> x(1003), y(1003), batched(1003);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  x[5] = std::numeric_limits<float>::quiet_NaN();
  y[17] = std::numeric_limits<float>::infinity();
  x[40] = -1e30f;
  y[41] = 1e30f;
  scene.field.clearances(x.data(), y.data(), static_cast<int>(x.size()), batched.data());
  int near_obstacle = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const float one = scene.field.clearance(x[i], y[i]);
    EXPECT_NEAR(batched[i], one, 1e-5f) << "point " << i << " (" << x[i] << ", " << y[i] << ")";
    near_obstacle += one < 1.0f;
  }
  EXPECT_GT(near_obstacle, 50);  // the points exercise the gathers, not only the cap
}

TEST(BatchedCollisionCheck, MatchesOneSampleAtATimeOnRandomBatches) {
  std::mt19937 rng(13);
  const DiffDriveModel model(test::jackal_limits());
  int compared = 0, invalid = 0;
  for (int scene_index = 0; scene_index < 4; ++scene_index) {
    const test::Scene scene = random_scene(rng);
    for (const auto& sched : {FidelitySchedule::uniform(0.05, 40, 16), FidelitySchedule::decremental(2.0, 20, 1.7, 16)}) {
      for (int variant = 0; variant < 3; ++variant) {
        CollisionCheckConfig cfg = test::test_collision_config();
        cfg.exact_check_distance = variant == 0 ? 0.15 : variant == 1 ? 10.0 : 0.5;
        cfg.circle_refinement_points = variant == 2 ? 0 : 4;
        cfg.sweep_subdivisions = variant == 1 ? 0 : 3;
        const FootprintCollisionChecker checker({0.508, 0.430}, 16, cfg);
        const RolloutEngine engine(model, sched);
        RolloutBatch b;
        const int n = 203;  // not a multiple of the vector width
        b.allocate(n, engine.steps());
        b.set_samples(n);
        std::normal_distribution<float> v(1.0f, 0.6f), w(0.0f, 1.2f);
        for (int s = 0; s < n; ++s)
          for (int t = 0; t < engine.steps(); ++t) {
            b.v_cmd(s, t) = v(rng);
            b.w_cmd(s, t) = w(rng);
          }
        const RolloutStart start{0.0, 0.0, std::uniform_real_distribution<double>(-0.5, 0.5)(rng), 0.8, 0.0};
        engine.propagate(start, b);
        engine.check_collisions(checker, scene.field, start, b);
        const Reference ref = reference_check(engine, checker, scene.field, start, b);
        int valid = 0;
        for (int s = 0; s < n; ++s) {
          const int fi = ref.first_invalid[static_cast<std::size_t>(s)];
          valid += fi < 0;
          invalid += fi >= 0;
          const int last = b.first_invalid[s] < 0 ? engine.steps() - 1 : b.first_invalid[s];
          for (int t = 0; t <= last && t < engine.steps(); ++t) {
            const double want = ref.clearance[static_cast<std::size_t>(s)][static_cast<std::size_t>(t)];
            if (std::isnan(want)) break;
            EXPECT_NEAR(b.clearance(s, t), want, kTolerance) << "sample " << s << " step " << t;
            ++compared;
          }
          if (b.first_invalid[s] != fi) {
            // Only a bound within rounding of the required clearance may decide differently.
            const int t = b.first_invalid[s] < 0 ? fi : fi < 0 ? b.first_invalid[s] : std::min(fi, b.first_invalid[s]);
            const double req = checker.required_clearance(checker.exact_pose_clearance(scene.field, {start.x, start.y, start.yaw}).body);
            EXPECT_NEAR(b.clearance(s, t), req, kTolerance) << "sample " << s << " decided differently at step " << t;
          }
        }
        EXPECT_NEAR(b.valid_count(), valid, 2);
      }
    }
  }
  EXPECT_GT(compared, 10000);
  EXPECT_GT(invalid, 100);  // the scenes make collisions, so both outcomes are compared
}

// The per-sample passes 8 lanes at a time and the gathered footprint lookups (what
// set_vector_lanes(true) selects) against one sample at a time: the same bits in every checked
// clearance, the same first invalid steps, minimum clearances and lookup counts, on random scenes
// (starts near obstacles too, so the required clearance is the start's clearance minus the
// tolerance), schedules (circle-only steps included), checker settings and batch sizes.
TEST(BatchedCollisionCheck, VectorLanesEqualScalarLanesBitForBit) {
  std::mt19937 rng(29);
  const DiffDriveModel model(test::jackal_limits());
  std::int64_t compared = 0, invalid = 0;
  for (int scene_index = 0; scene_index < 4; ++scene_index) {
    const test::Scene scene = random_scene(rng);
    for (const auto& sched : {FidelitySchedule::uniform(0.05, 40, 16), FidelitySchedule::decremental(2.0, 20, 1.7, 16)}) {
      for (int variant = 0; variant < 4; ++variant) {
        CollisionCheckConfig cfg = test::test_collision_config();
        cfg.exact_check_distance = variant == 0 ? 0.15 : variant == 1 ? 10.0 : variant == 2 ? 0.5 : 0.0;
        cfg.circle_refinement_points = variant == 2 ? 0 : 4;
        cfg.sweep_subdivisions = variant == 1 ? 0 : 3;
        const FootprintCollisionChecker checker({0.508, 0.430}, 16, cfg);
        RolloutEngine engine(model, sched);
        const int n = 197 + 8 * variant;  // 197 = 24 x 8 + 5: the scalar tail runs too
        RolloutBatch vec, one;
        vec.allocate(n, engine.steps());
        vec.set_samples(n);
        std::normal_distribution<float> v(1.0f, 0.6f), w(0.0f, 1.2f);
        for (int s = 0; s < n; ++s)
          for (int t = 0; t < engine.steps(); ++t) {
            vec.v_cmd(s, t) = v(rng);
            vec.w_cmd(s, t) = w(rng);
          }
        std::uniform_real_distribution<double> pos(-1.0, 4.0), side(-2.0, 2.0), yaw(-3.0, 3.0);
        const RolloutStart start = scene_index % 2 == 0 ? RolloutStart{0.0, 0.0, yaw(rng), 0.8, 0.0}
                                                        : RolloutStart{pos(rng), side(rng), yaw(rng), 0.5, 0.3};
        engine.propagate(start, vec);
        one = vec;
        engine.set_vector_lanes(true);
        const CollisionStatistics sv = engine.check_collisions(checker, scene.field, start, vec);
        engine.set_vector_lanes(false);
        const CollisionStatistics so = engine.check_collisions(checker, scene.field, start, one);
        ASSERT_EQ(sv.field_queries, so.field_queries);
        ASSERT_EQ(sv.states_checked, so.states_checked);
        ASSERT_EQ(vec.valid_count(), one.valid_count());
        for (int s = 0; s < n; ++s) {
          ASSERT_EQ(vec.first_invalid[s], one.first_invalid[s]) << "sample " << s;
          ASSERT_EQ(std::bit_cast<std::uint32_t>(vec.min_clearance[s]), std::bit_cast<std::uint32_t>(one.min_clearance[s]));
          invalid += one.first_invalid[s] >= 0;
          const int last = one.first_invalid[s] < 0 ? engine.steps() - 1 : one.first_invalid[s];
          for (int t = 0; t <= last; ++t, ++compared)
            ASSERT_EQ(std::bit_cast<std::uint32_t>(vec.clearance(s, t)), std::bit_cast<std::uint32_t>(one.clearance(s, t)))
                << "sample " << s << " step " << t << ", variant " << variant;
        }
      }
    }
  }
  EXPECT_GT(compared, 20000);
  EXPECT_GT(invalid, 200);
}

}  // namespace
}  // namespace ddpnav
