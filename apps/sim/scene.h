// The simulated street: the route, building blocks, vehicles, pedestrians
// and poles as boxes and cylinders in the local ENU frame (metres, ground
// at up = 0), their motion along the route, and ray casting against them
// (LiDAR returns, GNSS line-of-sight tests and facade reflections).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "apps/sim/scenario.h"

namespace skygraph::sim {

enum class ObjectKind { kBuilding, kBus, kCar, kVan, kTruck, kEgoCar, kPedestrian, kPole, kGround };
const char* ObjectKindName(ObjectKind kind);
constexpr unsigned KindBit(ObjectKind kind) { return 1u << static_cast<unsigned>(kind); }
// A vehicle of the scenario (not the rig's own car).
constexpr bool IsVehicle(ObjectKind k) {
  return k == ObjectKind::kBus || k == ObjectKind::kCar || k == ObjectKind::kVan || k == ObjectKind::kTruck;
}

// A box whose edges are vertical or horizontal, rotated about the vertical by yaw.
struct Box {
  ObjectKind kind = ObjectKind::kBuilding;
  int id = 0;  // buildings: block number; vehicles: order of the --vehicle flags (0-based); pedestrians: their
               // order; the rig's car: -1
  Eigen::Vector2d center_en = Eigen::Vector2d::Zero();  // ENU east, north of the footprint centre, metres
  double yaw_rad = 0.0;      // direction of the length axis, counter-clockwise from east
  double half_length_m = 1.0;
  double half_width_m = 1.0;
  double z_min_m = 0.0;      // bottom above the ground, metres
  double z_max_m = 1.0;      // top above the ground, metres
  bool reflective = false;   // its vertical faces reflect GNSS signals (buildings, buses, trucks)
};

struct Cylinder {  // a vertical cylinder (pole)
  ObjectKind kind = ObjectKind::kPole;
  int id = 0;  // order of the --pole flags
  Eigen::Vector2d center_en = Eigen::Vector2d::Zero();
  double radius_m = 0.1;
  double z_max_m = 6.0;
};

// Position on the route.
struct RoutePose {
  Eigen::Vector2d position_en = Eigen::Vector2d::Zero();
  Eigen::Vector2d tangent_en = Eigen::Vector2d(1.0, 0.0);  // unit, direction of travel
  Eigen::Vector2d left_en = Eigen::Vector2d(0.0, 1.0);     // unit, to the left
};

// The centre line of the street: the waypoints joined by straight pieces,
// every corner rounded by a circular arc of kCornerRadius_m (shorter where
// the segments are too short), so that everything moving along it turns
// smoothly instead of jumping sideways at a corner.
inline constexpr double kCornerRadius_m = 12.0;

class Route {
 public:
  explicit Route(const std::vector<Eigen::Vector2d>& waypoints);
  double length_m() const { return pieces_.empty() ? 0.0 : pieces_.back().start_m + pieces_.back().length_m; }
  // Pose at distance s along the centre line; before the start and after the
  // end the route continues straight along its first and last segment.
  RoutePose At(double along_m) const;
  int NumSegments() const { return static_cast<int>(points_.size()) - 1; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }

 private:
  struct Piece {
    double start_m = 0.0;   // along the route
    double length_m = 0.0;
    Eigen::Vector2d start = Eigen::Vector2d::Zero();
    Eigen::Vector2d dir = Eigen::Vector2d(1.0, 0.0);  // unit tangent at the start
    double curvature = 0.0;                            // 1/m, positive to the left; 0: straight
  };
  std::vector<Eigen::Vector2d> points_;
  std::vector<Piece> pieces_;
};

// Distance travelled along the route as a function of time, for a cruise
// speed with stops and a bounded acceleration (tabulated at 10 ms).
class Motion {
 public:
  Motion() = default;
  Motion(double start_along_m, double speed_mps, const std::vector<Stop>& stops, double acceleration_mps2,
         double duration_s);
  double AlongAt(double t_s) const;
  double SpeedAt(double t_s) const;
  bool moving() const { return moving_; }

 private:
  double start_m_ = 0.0;
  bool moving_ = false;
  double step_s_ = 0.01;
  std::vector<double> along_m_;
  std::vector<double> speed_mps_;
};

// The rig's state at one instant.
struct RigState {
  Eigen::Vector3d lidar_enu_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_enu_lidar = Eigen::Matrix3d::Identity();  // maps LiDAR (x fwd, y left, z up) into ENU
  double heading_rad = 0.0;  // clockwise from north
  Eigen::Vector3d antenna_enu_m = Eigen::Vector3d::Zero();
  double speed_mps = 0.0;    // along the route
};

// A vehicle of the scenario (not the rig's car) at one instant.
struct VehicleState {
  Box box;                   // box.id: the vehicle's id (order of the --vehicle flags)
  VehicleType type = VehicleType::kCar;
  double speed_mps = 0.0;    // along the route (negative: oncoming)
};

// A snapshot of the scene at one time.
struct SceneSnapshot {
  std::vector<Box> boxes;          // buildings first, then vehicles, pedestrians, the ego car
  std::vector<Cylinder> cylinders;
  // True when the ray (to infinity, or up to max_range) hits a box of the
  // given kind (any kind when kinds is empty). skip_box is not tested.
  bool Blocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
               const std::vector<ObjectKind>& kinds = {}, int skip_box = -1) const;
  // The kinds of the boxes the ray (to infinity, or up to max_range) hits,
  // as bits (1 << ObjectKind): Blocked for every kind in one pass.
  unsigned BlockingKinds(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m) const;
  // Index in boxes of the nearest box of the given kinds that the ray (to
  // infinity) enters, -1 when none.
  int NearestBlocker(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const std::vector<ObjectKind>& kinds) const;
  // The nearest surface along origin + r dir when it lies in (min_range,
  // max_range] (a nearer one hides what is behind it; the ground up = 0
  // included: kind kGround, id -1), by a 3-D test of every
  // box and cylinder: the reference that the LiDAR's column cast is checked
  // and timed against (test/sim/lidar_test.cc, bench/simulator_bench.cc).
  struct Hit {
    double range_m = 0.0;
    ObjectKind kind = ObjectKind::kGround;
    int id = -1;  // Box::id or Cylinder::id
  };
  std::optional<Hit> Cast3d(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                            double min_range_m = 0.0) const;
};

// The reflected path of a signal from direction u (unit ENU, towards the
// satellite) reaching the antenna via a vertical face: the mirror image of
// the antenna in the face's plane gives the excess path 2 d (n . u) (Hsu 2018).
struct Reflection {
  int box = -1;                 // reflecting box
  int face = -1;                // 0..3
  double excess_m = 0.0;        // extra path length over the direct one, metres
  Eigen::Vector3d point_enu_m = Eigen::Vector3d::Zero();  // specular point
};

class Scene {
 public:
  // Builds the static part (buildings, parked objects) and the motion of the
  // movers. The options must be valid except for what CheckPlacement tests.
  explicit Scene(const ScenarioOptions& options);
  // Everything at time t (seconds from the start).
  SceneSnapshot At(double t_s) const;
  RigState Rig(double t_s) const;
  const Route& route() const { return route_; }
  bool Dynamic() const { return RigMoves() || VehiclesMove(); }  // anything (rig or vehicle) moves
  bool RigMoves() const { return rig_motion_.moving(); }
  bool VehiclesMove() const;

  // For the LiDAR: what never moves (buildings, parked vehicles, pedestrians,
  // poles), and the moving vehicles on the route at t; the rig's own car is
  // not in either (it moves with the sensor: EgoCar).
  SceneSnapshot StaticPart() const;
  void MovingBoxes(double t_s, std::vector<Box>* boxes) const;
  // The vehicles on the route at t (ids as in the boxes).
  std::vector<VehicleState> Vehicles(double t_s) const;
  int NumVehicles() const { return static_cast<int>(movers_.size()); }
  // The rig's car at t (none for a tripod, --rig_vehicle=none).
  std::optional<Box> EgoCar(double t_s) const;
  // The rig's car in the LiDAR frame (x forward, y left, z up), grown by
  // margin_m on every side: min and max corners, metres. None for a tripod.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> EgoBoxInLidar(double margin_m) const;

  // Placement errors: objects inside buildings or overlapping the rig at
  // t = 0, the rig leaving the route, and over the whole duration (every
  // 0.2 s) a vehicle overlapping another vehicle, the rig, a pedestrian or a
  // pole. "" when fine.
  std::string CheckPlacement() const;
  // Shortest valid reflection of a signal from direction u_enu: the specular
  // point lies on a reflective face, and both legs are free of other objects.
  std::optional<Reflection> FindReflection(const SceneSnapshot& snap, const Eigen::Vector3d& antenna_enu,
                                           const Eigen::Vector3d& u_enu) const;
  // Excess path of a reflection on a given face (the same face at a nearby
  // time, for Doppler); nullopt when the geometry no longer holds.
  std::optional<double> ExcessOnFace(const SceneSnapshot& snap, int box, int face, const Eigen::Vector3d& antenna_enu,
                                     const Eigen::Vector3d& u_enu) const;

 private:
  struct Mover {
    VehicleSpec spec;
    Motion motion;
    Eigen::Vector3d size_m;
    int line = 0;
  };
  Box VehicleBox(const Mover& m, double t_s, int id) const;
  bool OnRoute(const Mover& m, double t_s) const;
  // The ground the rig occupies: its car, or a 0.6 m square under a tripod.
  Box RigFootprint(double t_s) const;
  std::string CheckTraffic() const;
  const ScenarioOptions options_;
  Route route_;
  std::vector<Box> buildings_;
  std::vector<Mover> movers_;
  Motion rig_motion_;
  std::vector<Box> pedestrians_;
  std::vector<Cylinder> poles_;
};

}  // namespace skygraph::sim
