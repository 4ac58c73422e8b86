// The batched rollout engine: S control sequences of K steps become states under a fidelity schedule
// and a motion model, as structure-of-arrays vectorised over the batch, then collision-checked.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "model/fidelity_schedule.hpp"
#include "model/motion_model.hpp"
#include "perception/costmap.hpp"
#include "perception/distance_field.hpp"
#include "planning/collision_checker.hpp"

namespace ddpnav {

/// The state a rollout starts from (odometry frame, measured velocities): the motion model's state.
using RolloutStart = MotionState;

/// One batch: the motion model's controls and states (MotionBatch: capacity x steps, column-major,
/// so the engine's loops run over time while vector operations run over the batch) plus what the
/// collision pass adds. Only the first `samples` rows are meaningful in a cycle.
struct RolloutBatch : MotionBatch {
  /// Sizes the arrays; allocates only when capacity or steps change.
  void allocate(int capacity, int steps);
  int capacity() const { return static_cast<int>(v_cmd.rows()); }
  int steps() const { return static_cast<int>(v_cmd.cols()); }
  /// Sets the active sample count (0 .. capacity).
  void set_samples(int n);
  int samples() const { return samples_; }
  bool valid(int s) const { return first_invalid[s] < 0; }
  int valid_count() const { return valid_count_; }

  // Conservative clearance (m) over the motion of step t (from the state before it to the state after).
  Eigen::ArrayXXf clearance;
  // Per sample: the smallest clearance over the checked steps, and the first invalid step (-1: valid).
  Eigen::ArrayXf min_clearance;
  Eigen::ArrayXi first_invalid;
  // Per-sample scratch of the collision pass, sized with the batch (so no pass ever allocates).
  Eigen::ArrayXf scratch_centre, scratch_body, scratch_translation, scratch_rotation;
  // The column being checked: centre and body clearance at step t's states, and the sweep bound.
  Eigen::ArrayXf scratch_here_centre, scratch_here_body, scratch_segment;
  // The column's states that need footprint points (sample indices).
  Eigen::ArrayXi scratch_index;

  int samples_ = 0;
  int valid_count_ = 0;
};

/// Counts of the work one collision pass did, for diagnostics and benchmarks.
struct CollisionStatistics {
  std::int64_t field_queries = 0;  // distance-field (or costmap) lookups
  std::int64_t states_checked = 0;
  double start_clearance = 0.0;    // body clearance bound at the start pose
  double required_clearance = 0.0; // what every segment had to keep
};

/// A costmap of 5 cm cells says only "this footprint point lies on an obstacle's cell", not how
/// deep: a body 2-7 cm from an obstacle already hits, and every way out may hit for longer than the
/// escape window. The exact clearance of the rectangle to the scan points near the start gives the
/// depth, so an escaping state may keep hitting as long as it gets no closer than the start.
struct CostmapEscapeDepth {
  const Vec2* points = nullptr;  // scan points that a state within the escape window can reach
  int count = 0;
  RectangleFootprint footprint;
  double start_clearance = 0.0;  // m: exact body clearance at the start (negative: overlap)
  double tolerance = 0.0;        // m: how much closer an escaping state may come
  /// Exact clearance (m) of the rectangle at (x, y) with heading (c, s) to the points: distance
  /// outside, minus the depth of the deepest point inside.
  double clearance(double x, double y, double c, double s) const;
  /// clearance(x, y, c, s) < limit, decided exactly as that comparison but stopping at the first
  /// point that comes closer, and without std::hypot for points that are clearly farther (it was
  /// most of a stuck cycle's cost: 1.0 s of window x every sample x every scan point nearby).
  bool comes_closer_than(double x, double y, double c, double s, double limit) const;
};

class RolloutEngine {
 public:
  /// `model` must outlive the engine; its MotionModel::propagate integrates the batch (vectorised
  /// for the diff drive, one state at a time for models without a batch form, e.g. the bicycle).
  RolloutEngine(const MotionModel& model, FidelitySchedule schedule);

  const FidelitySchedule& schedule() const { return schedule_; }
  int steps() const { return schedule_.steps(); }
  const MotionModel& model() const { return *model_; }

  /// Integrates the first batch.samples() control rows from `start` (MotionModel::propagate). Controls
  /// are clamped into the model's limits on the way (the batch's control arrays are left as given).
  void propagate(const RolloutStart& start, RolloutBatch& batch) const;

  /// Footprint checks on the distance field: per step, the schedule's collision_points prefix at the
  /// end state and the sweep bound over the step. A sample becomes invalid at its first step whose
  /// bound falls below the required clearance; later steps of that sample are not checked.
  CollisionStatistics check_collisions(const FootprintCollisionChecker& checker, const DistanceField& field,
                                       const RolloutStart& start, RolloutBatch& batch) const;

  /// Binary costmap checks (Log-MPPI): a step is in collision when the centre cell is at least
  /// inscribed, or when any of the schedule's collision_points prefix lands on a cell of at least
  /// `point_cost_threshold`. clearance holds 1 for free steps and 0 for colliding ones. When the
  /// start itself collides, a sample's hits before its first clear state are forgiven (escape) if
  /// that state comes within `escape_time` seconds.
  /// With `depth` (a robot stuck in colliding cells, see CostmapEscapeDepth), an escaping state
  /// must also keep the start's exact body clearance to depth's points, less its tolerance.
  CollisionStatistics check_costmap(const RollingCostmap& costmap, const FootprintCollisionChecker& checker,
                                    std::uint8_t point_cost_threshold, const RolloutStart& start, RolloutBatch& batch,
                                    double escape_time = 0.5, const CostmapEscapeDepth* depth = nullptr) const;

  /// Intervals as floats, indexed by step.
  const Eigen::ArrayXf& intervals() const { return intervals_; }

  /// Whether check_collisions runs its per-sample passes (which states need the footprint points,
  /// applying the sweep bound) 8 samples at a time (AVX2 builds) and the footprint points of a
  /// column's states in gathered blocks (FootprintCollisionChecker::refine_many), or one sample at
  /// a time (true by default). The two give the same bits (tests/planning/rollout_batch_test.cpp
  /// compares them).
  void set_vector_lanes(bool on) { vector_lanes_ = on; }
  static bool has_vector_lanes();

 private:
  /// check_collisions' footprint-point pass over step t's column: every live state whose
  /// whole-body circle cannot prove exact_check_distance gets checker.refine; body is updated.
  void refine_column(const FootprintCollisionChecker& checker, const DistanceField& field, int t, int k,
                     CollisionStatistics& stats, RolloutBatch& batch) const;
  /// check_collisions' last pass over step t's column: the sweep bound (scratch_segment) applied to
  /// every live sample (bisected where both ends are clear but the bound is not), invalidations
  /// counted into batch.valid_count_.
  void apply_column(const FootprintCollisionChecker& checker, const DistanceField& field, const RolloutStart& start,
                    int t, int k, double required, CollisionStatistics& stats, RolloutBatch& batch) const;

  /// One sample of apply_column (the scalar path, and the vector path's samples to bisect);
  /// returns whether it became invalid.
  bool apply_sample(const FootprintCollisionChecker& checker, const DistanceField& field, const RolloutStart& start,
                    int s, int t, int k, double required, CollisionStatistics& stats, RolloutBatch& batch) const;

  const MotionModel* model_;
  FidelitySchedule schedule_;
  Eigen::ArrayXf intervals_;
  bool vector_lanes_ = true;
};

}  // namespace ddpnav
