// The harness's contact test uses the Jackal's collision geoms (chassis box + four wheels), not the
// rectangle that holds them: the difference decides episodes at 2 m/s (docs/PLANT.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "sim/collision_body.hpp"
#include "sim/cylinder_index.hpp"
#include "sim/simulation_config.hpp"
#include "../shipped_config.hpp"

namespace ddpnav {
namespace {

const CollisionBody kJackal = test::shipped_simulation("gazebo").body_geometry.body();

bool touches(const CollisionBody& body, const Pose2& pose, Circle c) {
  const CylinderIndex index({c});
  return body.intersects(index, pose);
}

TEST(CollisionBody, JackalEnvelopeIsTheHarnessRectangle) {
  ASSERT_EQ(kJackal.parts().size(), 5u);
  const RectangleFootprint e = kJackal.envelope();
  EXPECT_NEAR(e.length, 2 * (0.131 + 0.098), 1e-12);     // wheels reach x = +-0.229
  EXPECT_NEAR(e.width, 2 * (0.187795 + 0.020), 1e-12);   // wheel outer faces at y = +-0.2078
}

TEST(CollisionBody, GapsTheEnvelopeFillsAreFree) {
  const CollisionBody envelope = CollisionBody::rectangle(kJackal.envelope());
  const Pose2 origin{};
  // Beside the chassis between the wheels (the box ends at y = 0.155, wheels span |x| >= 0.033).
  const Circle side{{0.0, 0.19}, 0.01};
  EXPECT_TRUE(touches(envelope, origin, side));
  EXPECT_FALSE(touches(kJackal, origin, side));
  // In front of the box between the front wheels (box front at x = 0.21, wheels' at 0.229).
  const Circle front{{0.225, 0.0}, 0.01};
  EXPECT_TRUE(touches(envelope, origin, front));
  EXPECT_FALSE(touches(kJackal, origin, front));
  // Outside every part the clearance is the distance to the nearest part.
  EXPECT_NEAR(kJackal.clearance(CylinderIndex({front}), origin, 1.0), 0.225 - 0.21 - 0.01, 1e-12);
  EXPECT_NEAR(kJackal.distance_to({0.0, 0.19}, origin), 0.131 - 0.098, 1e-12);  // the wheels' inner ends
}

TEST(CollisionBody, EveryPartTouchesWhereItIs) {
  const Pose2 origin{};
  EXPECT_TRUE(touches(kJackal, origin, {{0.215, 0.0}, 0.01}));          // chassis front face
  EXPECT_TRUE(touches(kJackal, origin, {{0.131, -0.215}, 0.01}));       // front right wheel's outer face
  EXPECT_TRUE(touches(kJackal, origin, {{-0.235, 0.19}, 0.01}));        // rear left wheel's back
  EXPECT_FALSE(touches(kJackal, origin, {{0.131, -0.225}, 0.01}));      // 7 mm beyond that face
}

TEST(CollisionBody, PartsTurnAndMoveWithThePose) {
  const Pose2 pose{2.0, -1.0, M_PI / 2};  // body x along world y
  // The body point (0.215, 0) in front of the chassis is the world point (2.0, -0.785).
  EXPECT_TRUE(touches(kJackal, pose, {{2.0, -1.0 + 0.215}, 0.01}));
  // The side gap at body (0, 0.19) is world (1.81, -1.0).
  EXPECT_FALSE(touches(kJackal, pose, {{2.0 - 0.19, -1.0}, 0.01}));
  int which = -1;
  // 5 mm in front of the front left wheel, body (0.234, 0.1878), is world (1.8122, -0.766).
  const CylinderIndex index({{{9.0, 9.0}, 0.1}, {{2.0 - 0.187795, -1.0 + 0.131 + 0.098 + 0.005}, 0.01}});
  EXPECT_TRUE(kJackal.intersects(index, pose, &which));
  EXPECT_EQ(which, 1);
}

TEST(CollisionBody, RejectsSizesThatAreNotPositiveAndFinite) {
  EXPECT_THROW(CollisionBody::rectangle({0.0, 0.4}), std::invalid_argument);
  EXPECT_THROW(CollisionBody::chassis_and_wheels({0.42, 0.31}, 0.131, 0.19, std::nan(""), 0.04), std::invalid_argument);
  EXPECT_THROW(CollisionBody::chassis_and_wheels({0.42, std::numeric_limits<double>::infinity()}, 0.131, 0.19, 0.098, 0.04),
               std::invalid_argument);
}

}  // namespace
}  // namespace ddpnav
