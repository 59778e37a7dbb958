// Bus tracks (perception/tracker.h): prediction of the constant-velocity
// filter, gating and global nearest-neighbour assignment, tracks kept while
// hidden and dropped when the sensor sees through them, tracks hidden by the
// vehicle's own body kept longer, and LookInto (with the footprint's shadow).
#include "perception/tracker.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

// A 12.8 x 2.5 x 4.4 m bus box along x at (x, y).
Box3 Bus(double x, double y) {
  Box3 b;
  b.center_m = Eigen::Vector3d(x, y, 0.3);
  b.half_extent_m = Eigen::Vector3d(6.4, 1.25, 2.2);
  return b;
}

BusMeasurement Seen(double x, double y) {
  BusMeasurement m;
  m.box = Bus(x, y);
  return m;
}

RayEvidence Hidden(const Box3&) { return RayEvidence{10, 0, 0}; }

TEST(Tracker, PredictsAConstantVelocity) {
  TrackerOptions o;
  EXPECT_EQ(o.Validate(), "");
  BusTracker tracker(o);
  // A bus at 8 m/s along x, seen every 0.1 s.
  for (int k = 0; k <= 20; ++k) tracker.Update(0.1 * k, {Seen(0.8 * k, 4.0)}, Hidden);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& t = tracker.tracks()[0];
  EXPECT_NEAR(t.state[2], 8.0, 0.2);
  EXPECT_NEAR(t.state[3], 0.0, 0.2);
  std::vector<int> ids;
  const std::vector<Box3> at = tracker.Predict(2.5, &ids);  // half a second later
  ASSERT_EQ(at.size(), 1u);
  EXPECT_NEAR(at[0].center_m.x(), 20.0, 0.2);
  EXPECT_NEAR(at[0].center_m.y(), 4.0, 0.05);
  EXPECT_EQ(ids, std::vector<int>{0});
  EXPECT_EQ(tracker.tracks_started(), 1);
}

// A bus at 5 m/s along x whose detected centre creeps sideways by 0.05 m a
// scan (the extended centre of a face emerging from a shadow): the plain
// constant-velocity filter takes that for 0.5 m/s of lateral speed and
// predicts the bus 1.5 m off the lane 3 s later; kept along the bus's long
// axis, the track keeps its lane and its speed, and its covariance stays
// symmetric and positive definite.
TEST(Tracker, AlongHeadingKeepsTheBusInItsLane) {
  const auto run = [](bool along) {
    TrackerOptions o;
    o.along_heading = along;
    BusTracker tracker(o);
    for (int k = 0; k <= 20; ++k) tracker.Update(0.1 * k, {Seen(0.5 * k, 4.0 + 0.05 * k)}, Hidden);
    return tracker;
  };
  const BusTracker plain = run(false), along = run(true);
  ASSERT_EQ(plain.tracks().size(), 1u);
  ASSERT_EQ(along.tracks().size(), 1u);
  EXPECT_GT(plain.tracks()[0].state[3], 0.3);
  EXPECT_NEAR(along.tracks()[0].state[3], 0.0, 1e-9);  // no speed across the bus's x axis
  EXPECT_NEAR(along.tracks()[0].state[2], 5.0, 0.3);
  const double y_plain = plain.Predict(5.0)[0].center_m.y(), y_along = along.Predict(5.0)[0].center_m.y();
  EXPECT_GT(y_plain, 6.0);  // 1.5 m past the last detection's 5.0 m
  EXPECT_NEAR(y_along, 5.0, 0.4);
  const Eigen::Matrix4d P = along.tracks()[0].cov;
  EXPECT_NEAR((P - P.transpose()).norm(), 0.0, 1e-9);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(P).eigenvalues().minCoeff(), 0.0);
  TrackerOptions bad;
  bad.lateral_speed_sigma_mps = 0.0;
  EXPECT_NE(bad.Validate(), "");
}

// The tracker's frame is the rig's dead-reckoned one: an error of the rig's
// velocity (here 0.8 m/s across the street) makes a bus beside it drift
// sideways in that frame although it keeps its lane (family seed 13077).
// Kept along the bus's axis, the filter lags behind the detections; at
// the time of a detection the track is placed where it was seen
// (detection_place_s), later on its filtered state.
TEST(Tracker, ATrackJustDetectedIsWhereItWasSeen) {
  const auto run = [](double place_s) {
    TrackerOptions o;
    o.detection_place_s = place_s;
    BusTracker tracker(o);
    for (int k = 0; k <= 30; ++k) tracker.Update(0.1 * k, {Seen(0.5 * k, 4.0 - 0.08 * k)}, Hidden);
    return tracker;
  };
  const BusTracker filtered = run(0.0), placed = run(0.1);
  const double seen_y = 4.0 - 0.08 * 30, seen_x = 0.5 * 30;
  const double lag = filtered.Predict(3.0)[0].center_m.y() - seen_y;
  EXPECT_GT(lag, 0.3);  // what the filter alone gives
  const Box3 now = placed.Predict(3.0)[0];
  EXPECT_NEAR(now.center_m.y(), seen_y, 1e-9);
  EXPECT_NEAR(now.center_m.x(), seen_x, 1e-9);
  const Box3 soon = placed.Predict(3.05)[0];  // moved on by the track's velocity
  EXPECT_NEAR(soon.center_m.x(), seen_x + 0.05 * placed.tracks()[0].state[2], 1e-9);
  // Past detection_place_s: the filtered state, as without it.
  EXPECT_NEAR(placed.Predict(3.5)[0].center_m.y(), filtered.Predict(3.5)[0].center_m.y(), 1e-9);
  TrackerOptions bad;
  bad.detection_place_s = -1.0;
  EXPECT_NE(bad.Validate(), "");
}

BusMeasurement Possible(double x, double y) {
  BusMeasurement m = Seen(x, y);
  m.possible = true;
  m.extension_m = 4.8;  // 8 m of its face seen
  return m;
}

// A bus that draws alongside a car whose LiDAR is on its front bumper and
// then stops (family seed 15099): the car's body cuts one end of its face,
// so each scan sees only a possible bus, where the bus stands. The track,
// still at the bus's 6 m/s, runs past it; the rays then pass through its
// predicted box and it is dropped. With possible_updates the possible bus
// moves the confirmed track: it stops with the bus and is kept. A possible
// bus starts no track and does not move an unconfirmed one.
TEST(Tracker, APossibleBusMovesAConfirmedTrack) {
  // The bus stops at x = 6 at t = 1.0 s; the rays see its face where a box
  // covers most of it and through a box that has run half its length or
  // more beyond it.
  const auto look = [](const Box3& b) {
    return std::abs(b.center_m.x() - 6.0) < 5.0 ? RayEvidence{0, 50, 2} : RayEvidence{0, 3, 40};
  };
  const auto run = [&](bool updates, double keep_s, double until_s) {
    TrackerOptions o;
    o.possible_updates = updates;
    o.possible_keep_s = keep_s;
    BusTracker tracker(o);
    for (int k = 0; k < 10; ++k) tracker.Update(0.1 * k, {Seen(0.6 * k, 4.0)}, look);
    for (int k = 10; 0.1 * k <= until_s + 1e-9; ++k) tracker.Update(0.1 * k, {Possible(6.0, 4.0)}, look);
    return tracker;
  };
  const BusTracker plain = run(false, 8.0, 3.0), moved = run(true, 8.0, 3.0);
  EXPECT_TRUE(plain.tracks().empty());  // seen through once it ran past the bus
  ASSERT_EQ(moved.tracks().size(), 1u);
  EXPECT_EQ(moved.tracks()[0].hits, 10);  // a possible bus is not a detection
  EXPECT_NEAR(moved.tracks()[0].state[2], 0.0, 1.0);  // from 6 m/s
  EXPECT_NEAR(moved.Predict(3.0)[0].center_m.x(), 6.0, 0.3);
  EXPECT_EQ(moved.tracks_started(), 1);
  // Kept possible_keep_s after its last detection (0.9 s), face_keep_s (8 s) at least.
  EXPECT_EQ(run(true, 8.0, 8.8).tracks().size(), 1u);
  EXPECT_TRUE(run(true, 8.0, 9.0).tracks().empty());
  EXPECT_EQ(run(true, 12.0, 12.8).tracks().size(), 1u);
  EXPECT_TRUE(run(true, 12.0, 13.0).tracks().empty());
  // No track from a possible bus alone; an unconfirmed track (one detection) is not moved.
  BusTracker fresh{TrackerOptions()};
  fresh.Update(0.0, {Possible(0.0, 4.0)}, look);
  EXPECT_TRUE(fresh.tracks().empty());
  fresh.Update(0.1, {Seen(6.0, 4.0)}, look);
  fresh.Update(0.2, {Possible(7.0, 4.0)}, look);
  ASSERT_EQ(fresh.tracks().size(), 1u);
  EXPECT_NEAR(fresh.tracks()[0].state[0], 6.0, 1e-9);
  EXPECT_EQ(fresh.tracks_started(), 1);
  TrackerOptions bad;
  bad.possible_keep_s = -1.0;
  EXPECT_NE(bad.Validate(), "");
}

TEST(Tracker, GatesAndAssignsNearestFirst) {
  BusTracker tracker{TrackerOptions()};
  tracker.Update(0.0, {Seen(0.0, 4.0), Seen(0.0, -4.0)}, Hidden);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const int left = tracker.tracks()[0].state[1] > 0 ? tracker.tracks()[0].id : tracker.tracks()[1].id;
  // Both move 1 m; given in the other order: each still goes to its own track.
  tracker.Update(0.1, {Seen(1.0, -4.0), Seen(1.0, 4.2)}, Hidden);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  for (const Track& t : tracker.tracks()) {
    EXPECT_EQ(t.hits, 2);
    if (t.id == left) EXPECT_GT(t.state[1], 4.0);
    else EXPECT_LT(t.state[1], -3.9);
  }
  // A detection beyond the gate (3 m) starts a track of its own.
  tracker.Update(0.2, {Seen(1.0, 4.2), Seen(1.0, -4.0), Seen(1.0, 9.0)}, Hidden);
  EXPECT_EQ(tracker.tracks().size(), 3u);
  EXPECT_EQ(tracker.tracks_started(), 3);
}

TEST(Tracker, KeptWhileHiddenDroppedWhenSeenThrough) {
  TrackerOptions o;
  o.max_unseen_s = 1.0;
  o.max_hidden_s = 3.0;
  BusTracker tracker(o);
  tracker.Update(0.0, {Seen(0.0, 4.0)}, Hidden);
  // No ray reaches it: kept on its prediction for max_unseen_s.
  tracker.Update(0.5, {}, Hidden);
  EXPECT_EQ(tracker.tracks().size(), 1u);
  tracker.Update(1.1, {}, Hidden);
  EXPECT_TRUE(tracker.tracks().empty());
  // Its face is seen but it no longer looks like a bus: kept up to max_hidden_s after its detection.
  tracker.Update(2.0, {Seen(0.0, 4.0)}, Hidden);
  const auto face = [](const Box3&) { return RayEvidence{0, 50, 2}; };
  for (double t = 2.5; t < 4.95; t += 0.5) {
    tracker.Update(t, {}, face);
    EXPECT_EQ(tracker.tracks().size(), 1u) << t;
  }
  tracker.Update(5.1, {}, face);
  EXPECT_TRUE(tracker.tracks().empty());
  // The sensor sees through where it should be: gone at once.
  tracker.Update(6.0, {Seen(0.0, 4.0)}, Hidden);
  tracker.Update(6.1, {}, [](const Box3&) { return RayEvidence{0, 3, 40}; });
  EXPECT_TRUE(tracker.tracks().empty());
  TrackerOptions bad;
  bad.through_fraction = 0.0;
  EXPECT_NE(bad.Validate(), "");
}

// A bus alongside a car that keeps pace: its face is seen where the track
// predicts it, but too little of it to be a bus again. A confirmed track is
// kept up to face_keep_s; one seen as a bus once, or whose face is seen
// poorly, only up to max_hidden_s.
TEST(Tracker, ConfirmedTrackWithItsFaceSeenIsKeptLonger) {
  TrackerOptions o;
  o.max_unseen_s = 1.0;
  o.max_hidden_s = 3.0;
  o.face_keep_s = 8.0;
  o.face_confirm_hits = 3;
  o.face_min_points = 20;
  const auto good = [](const Box3&) { return RayEvidence{0, 50, 2}; };
  const auto poor = [](const Box3&) { return RayEvidence{0, 10, 2}; };  // too few returns at the face
  const auto last_time = [&](int hits, const BusTracker::Look& look) {
    BusTracker tracker(o);
    for (int k = 0; k < hits; ++k) tracker.Update(0.1 * k, {Seen(0.0, 4.0)}, Hidden);
    const double t0 = 0.1 * (hits - 1);
    double t = t0;
    while (t < t0 + 20.0) {
      tracker.Update(t + 0.1, {}, look);
      if (tracker.tracks().empty()) break;
      t += 0.1;
    }
    return t - t0;  // kept this long after the last detection
  };
  EXPECT_NEAR(last_time(3, good), 8.0, 0.11);
  EXPECT_NEAR(last_time(1, good), 3.0, 0.11);  // not confirmed
  EXPECT_NEAR(last_time(3, poor), 3.0, 0.11);  // face not seen well
  // Face gaps up to max_unseen_s are bridged; a longer one ends the extension.
  BusTracker tracker(o);
  for (int k = 0; k < 3; ++k) tracker.Update(0.1 * k, {Seen(0.0, 4.0)}, Hidden);
  tracker.Update(2.0, {}, good);
  tracker.Update(3.5, {}, poor);  // 1.5 s after the last good face, 3.3 s after the detection
  EXPECT_TRUE(tracker.tracks().empty());
  TrackerOptions bad;
  bad.face_min_points = 0;
  EXPECT_NE(bad.Validate(), "");
}

// A bus beside a car whose LiDAR is on its front bumper: once the bus is
// behind the sensor, the car's body hides it and no ray reaches it. Kept on
// its prediction for ego_hidden_keep_s, not just max_unseen_s; a track that
// is unseen for another reason is not.
TEST(Tracker, TrackHiddenByTheVehicleItselfIsKeptLonger) {
  TrackerOptions o;
  o.max_unseen_s = 1.0;
  o.max_hidden_s = 3.0;
  o.ego_hidden_keep_s = 5.0;
  EXPECT_EQ(o.Validate(), "");
  const auto ego_shadow = [](const Box3&) {
    RayEvidence e;
    e.probes = 9;
    e.shadowed = 6;
    return e;
  };
  const auto kept_for = [&](const BusTracker::Look& look) {
    BusTracker tracker(o);
    tracker.Update(0.0, {Seen(0.0, 4.0)}, Hidden);
    double t = 0.0;
    while (t < 20.0 && !tracker.tracks().empty()) tracker.Update(t += 0.1, {}, look);
    return t;
  };
  EXPECT_NEAR(kept_for(ego_shadow), 5.1, 0.11);
  EXPECT_NEAR(kept_for(Hidden), 1.1, 0.11);  // something nearer hides it, the footprint does not
  const auto partly = [](const Box3&) {
    RayEvidence e;
    e.probes = 9;
    e.shadowed = 3;  // fewer than half of its probes in the shadow
    return e;
  };
  EXPECT_NEAR(kept_for(partly), 1.1, 0.11);
  o.ego_hidden_keep_s = 0.0;  // off: as any unseen track
  EXPECT_NEAR(kept_for(ego_shadow), 1.1, 0.11);
  o.ego_hidden_keep_s = -1.0;
  EXPECT_NE(o.Validate(), "");
}

// A parked bus that a passing car's body then hides (seed 62 of the random
// family: the held box ran 0.3 m/s ahead of the bus, 3.4 m off after 10 s):
// its detected centre creeps 0.03 m a scan along it for its last second
// (the extended centre of a face going into the car's shadow), which the
// filter takes for a few tenths of a m/s. Held at rest once it is no longer
// detected, it stays where it was last seen; without the rule it drifts.
// A moving bus (5 m/s) is held on its velocity either way.
TEST(Tracker, SlowHeldTrackIsHeldAtRest) {
  const auto ego_shadow = [](const Box3&) {
    RayEvidence e;
    e.probes = 9;
    e.shadowed = 9;
    return e;
  };
  const auto held_at = [&](double rest_speed_mps, double speed_mps, double* speed_estimate) {
    TrackerOptions o;
    o.rest_speed_mps = rest_speed_mps;
    EXPECT_EQ(o.Validate(), "");
    BusTracker tracker(o);
    double x = 0.0;
    for (int k = 0; k <= 30; ++k) {
      x = speed_mps * 0.1 * k + (k > 20 ? 0.03 * (k - 20) : 0.0);
      tracker.Update(0.1 * k, {Seen(x, 4.0)}, Hidden);
    }
    *speed_estimate = tracker.tracks().at(0).state.tail<2>().norm();
    for (int k = 31; k <= 80; ++k) tracker.Update(0.1 * k, {}, ego_shadow);  // 5 s behind the car's body
    EXPECT_EQ(tracker.tracks().size(), 1u);
    return tracker.Predict(8.0).at(0).center_m.x() - (x + speed_mps * 5.0);  // off where the bus is
  };
  double v_parked = 0.0, v_moving = 0.0;
  const double off_default = held_at(0.5, 0.0, &v_parked);
  EXPECT_GT(v_parked, 0.1);  // the creep, taken for speed
  EXPECT_LT(v_parked, 0.5);
  EXPECT_NEAR(off_default, 0.0, 0.15);
  const double off_off = held_at(0.0, 0.0, &v_parked);
  EXPECT_GT(std::abs(off_off), 0.5);  // rest_speed_mps = 0: the plain constant-velocity drift
  const double moving_default = held_at(0.5, 5.0, &v_moving), moving_off = held_at(0.0, 5.0, &v_moving);
  EXPECT_GT(v_moving, 4.5);
  EXPECT_DOUBLE_EQ(moving_default, moving_off);  // (its creep, 0.3 m/s more, carried 5 s: 1.5 m either way)
  TrackerOptions bad;
  bad.rest_speed_mps = -1.0;
  EXPECT_NE(bad.Validate(), "");
}

TEST(Tracker, FootprintOverlapIsTheSmallerFootprintsCoveredFraction) {
  EXPECT_NEAR(FootprintOverlap(Bus(0.0, 4.0), Bus(0.0, 4.0)), 1.0, 1e-12);
  EXPECT_NEAR(FootprintOverlap(Bus(0.0, 4.0), Bus(6.4, 4.0)), 0.5, 0.05);   // half a bus along
  EXPECT_NEAR(FootprintOverlap(Bus(0.0, 4.0), Bus(0.0, 5.25)), 0.5, 0.08);  // half a bus across
  EXPECT_EQ(FootprintOverlap(Bus(0.0, 4.0), Bus(0.0, 6.6)), 0.0);           // side by side, 0.1 m apart
  EXPECT_EQ(FootprintOverlap(Bus(0.0, 4.0), Bus(13.0, 4.0)), 0.0);          // nose to tail
  Box3 across = Bus(0.0, 4.0);
  across.axes.col(0) = Eigen::Vector3d::UnitY();
  across.axes.col(1) = -Eigen::Vector3d::UnitX();
  EXPECT_NEAR(FootprintOverlap(Bus(0.0, 4.0), across), 2.5 / 12.8, 0.06);  // a cross: the band of the width
  Box3 car = Bus(0.0, 4.0);
  car.half_extent_m = Eigen::Vector3d(2.3, 0.9, 0.7);
  EXPECT_NEAR(FootprintOverlap(car, Bus(0.0, 4.0)), 1.0, 1e-12);  // a small box inside: all of it
}

// A bus seen for a second whose extended box then jumps 4 m along it (a
// face joined across a shadow, an extension flipped): beyond the 3 m gate,
// the detection starts a second track, and the old one, kept by the bus's
// face at its predicted box, stands half over the new one. Two buses cannot
// stand in one place: the track detected longer ago goes.
TEST(Tracker, TwoTracksOfOneBusAreOne) {
  const auto face = [](const Box3&) { return RayEvidence{0, 50, 0}; };
  const auto run = [&](double max_overlap) {
    TrackerOptions o;
    o.max_overlap = max_overlap;
    EXPECT_EQ(o.Validate(), "");
    BusTracker tracker(o);
    for (int k = 0; k <= 10; ++k) tracker.Update(0.1 * k, {Seen(0.0, 4.0)}, face);
    for (int k = 11; k <= 20; ++k) tracker.Update(0.1 * k, {Seen(4.0, 4.0)}, face);
    return tracker;
  };
  const BusTracker off = run(0.0), on = run(0.3);
  EXPECT_EQ(off.tracks().size(), 2u);  // the ghost at x = 0 and the bus at x = 4
  ASSERT_EQ(on.tracks().size(), 1u);
  EXPECT_NEAR(on.tracks()[0].state.x(), 4.0, 0.05);
  EXPECT_EQ(on.tracks()[0].id, 1);
  // Two buses side by side (a lane apart) are two tracks.
  BusTracker pair{TrackerOptions()};
  for (int k = 0; k <= 10; ++k) pair.Update(0.1 * k, {Seen(0.0, 4.0), Seen(3.0, 7.2)}, face);
  EXPECT_EQ(pair.tracks().size(), 2u);
  TrackerOptions bad;
  bad.max_overlap = 1.5;
  EXPECT_NE(bad.Validate(), "");
}

// A bumper LiDAR's footprint (the car behind the sensor): a box beside the
// car behind it is in its shadow, one ahead is not; a footprint around the
// sensor itself tells nothing.
TEST(Tracker, LookIntoCountsTheProbesInTheFootprintsShadow) {
  AxisBox car;
  car.min_m = Eigen::Vector3f(-4.85f, -1.0f, -0.83f);
  car.max_m = Eigen::Vector3f(-0.05f, 1.0f, 0.72f);
  Box3 beside = Bus(-6.0, 2.5);  // x -12.4..0.4, near face at y = 1.25
  beside.center_m.z() = 1.4;     // the bus stands on the road, 0.83 m below the sensor
  const RayEvidence hidden = LookInto(Points(), beside, 0.5, car);
  EXPECT_EQ(hidden.probes, 9);
  EXPECT_GE(2 * hidden.shadowed, hidden.probes) << hidden.shadowed;
  const RayEvidence ahead = LookInto(Points(), Bus(10.0, 3.0), 0.5, car);
  EXPECT_EQ(ahead.probes, 9);
  EXPECT_EQ(ahead.shadowed, 0);
  EXPECT_EQ(LookInto(Points(), beside, 0.5).probes, 0);  // no footprint
  AxisBox around = car;
  around.max_m.x() = 1.0f;  // holds the sensor
  EXPECT_EQ(LookInto(Points(), beside, 0.5, around).probes, 0);
  EXPECT_TRUE(car.SegmentCrosses(Eigen::Vector3d(-8.0, 0.0, 0.0)));
  EXPECT_FALSE(car.SegmentCrosses(Eigen::Vector3d(-0.1, 0.0, 3.0)));   // steeply up, over the car's front
  EXPECT_FALSE(car.SegmentCrosses(Eigen::Vector3d(-0.02, 0.0, 0.0)));  // ends before it
}

TEST(Tracker, LookIntoCountsRaysInFrontAtTheFaceAndThrough) {
  const Box3 bus = Bus(0.0, 5.0);  // near face at y = 3.75
  Points p;
  p.emplace_back(0.0f, 2.0f, 0.0f);    // in front (a pedestrian)
  p.emplace_back(1.0f, 3.8f, 0.0f);    // at the face
  p.emplace_back(-1.0f, 3.7f, 0.5f);   // at the face
  p.emplace_back(2.0f, 9.0f, 0.0f);    // behind: seen through
  p.emplace_back(0.0f, -5.0f, 0.0f);   // another direction
  p.emplace_back(30.0f, 3.0f, 0.0f);   // outside the box's azimuths
  const RayEvidence e = LookInto(p, bus, 0.5);
  EXPECT_EQ(e.blocked, 1);
  EXPECT_EQ(e.face, 2);
  EXPECT_EQ(e.through, 1);
}

// A predicted box a little off its bus: past the bus's true end (0.6 m
// short of the predicted one) the sensor sees the far background, and the
// bus's face stands 0.8 m behind the predicted face. Without an inset both
// are "seen through"; inset by 1 m they are not counted, while a box with
// nothing in it at all is still seen through.
TEST(Tracker, LookIntoInsetDoesNotTakeAnOffsetBusForAGoneOne) {
  const Box3 predicted = Bus(0.0, 5.0);  // x -6.4..6.4, near face at y = 3.75
  Points p;
  p.emplace_back(18.3f, 11.25f, 0.0f);  // enters the predicted box at x = 6.1, past the bus's end at x = 5.8
  p.emplace_back(2.0f, 4.55f, 0.0f);   // the bus's face, 0.8 m behind the predicted one
  p.emplace_back(-2.0f, 4.55f, 0.5f);  // ... and again
  const RayEvidence whole = LookInto(p, predicted, 0.7);
  EXPECT_EQ(whole.through, 3);
  EXPECT_EQ(whole.face, 0);
  const RayEvidence inset = LookInto(p, predicted, 0.7, std::nullopt, 1.0);
  EXPECT_EQ(inset.through, 0);
  EXPECT_EQ(inset.face, 0);
  EXPECT_EQ(inset.blocked, 0);
  // Nothing where the box is: rays across its middle reach 20 m.
  Points empty;
  for (float x = -4.0f; x <= 4.0f; x += 1.0f) empty.emplace_back(x * 4.0f, 20.0f, 0.0f);
  const RayEvidence gone = LookInto(empty, predicted, 0.7, std::nullopt, 1.0);
  EXPECT_EQ(gone.through, 9);
  EXPECT_EQ(LookInto(empty, predicted, 0.7).through, 9);
}

}  // namespace
}  // namespace skygraph::perception
