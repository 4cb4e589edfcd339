#ifndef COOPNAV__VEHICLE__SENSOR_LAYER_HPP_
#define COOPNAV__VEHICLE__SENSOR_LAYER_HPP_

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "coopnav/escape/kinodynamic_planner.hpp"
#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/kinematics/car_params.hpp"
#include "coopnav/occupancy/occupancy_grid.hpp"
#include "coopnav/sensing/range_sensor.hpp"
#include "coopnav/tiji/corridor.hpp"

namespace coopnav::vehicle
{

/// Tuning of the sensor-driven layer (YAML keys sensor.*, occupancy.*, escape.*).
struct SensorLayerParams
{
  sensing::RangeSensorParams sensor;
  occupancy::GridParams grid;
  escape::EscapeParams escape;
  double keep_radius_m{60.0};      ///< grid cells further than this from the car are forgotten
  double body_margin_m{0.3};       ///< footprint growth in every test against the grid
  /// An escape being driven is dropped only if its rest meets the grid with this smaller
  /// margin, and a new one may start from a pose that is blocked only with the full margin:
  /// the grid grows as the car passes the obstacle, by a cell or two near its edges.
  double abort_margin_m{0.1};
  double dodge_range_m{18.0};      ///< plan an escape once the block is this close (rear axle)
  /// Waiting for an escape, the car stops this far (rear axle) before the first blocked pose:
  /// it only drives forward, and swerving around a parked car takes room (an escape from
  /// right behind it does not exist, measured: every solve failed).
  double standoff_m{10.0};
  double goal_clear_m{3.0};        ///< goal stretch begins this far past the last blocked pose
  double goal_stretch_m{10.0};     ///< ... and is this long
  double left_m{4.0};              ///< an escape stays within this far left of the lane centre
  double right_m{1.0};             ///< ... and this far right
  double retry_s{0.5};             ///< next escape attempt after a failed or deferred one
  double oncoming_clear_m{60.0};   ///< nobody but followers this close when a dodge starts
};

/// A stretch of the corridor where the car's footprint (rear axle on the centre line, grown
/// by body_margin_m) meets an occupied cell: from the first blocked pose to the last one
/// before the lane is free again.
struct Blockage
{
  double begin_cs_m{0.0};
  double end_cs_m{0.0};
  /// Still blocked where the search ended (search_beyond_m past begin): the lane may be
  /// blocked all the way (a replan case), or the grid has not seen its end yet.
  bool open_ended{false};
};

/// \brief The SDL of one car (thesis §5.5): a simulated range sensor (ray casting against the
/// ground-truth obstacles), an OctoMap occupancy grid filled from its scans, the blocked test
/// of the car's lane ahead, and the OMPL kinodynamic escape around what the grid holds.
/// Only what the sensor saw reaches the grid; the ground truth is used by the sensor alone.
/// Not thread-safe.
class SensorLayer
{
public:
  SensorLayer(const kinematics::CarParams & car, const SensorLayerParams & params,
              std::vector<sensing::Shape> world, std::uint64_t seed);

  /// Scans from the front bumper if a scan is due. Skipped while no obstacle of the world is
  /// within sensor range: a scan without a return only marks free cells, and free and unknown
  /// cells block nothing, so no blocked test could tell the difference.
  /// \return true if a scan went into the grid (only then can a blocked test change).
  bool sense(const kinematics::State & car, double now_s);

  /// The first blockage of the corridor between cs_from_m and cs_to_m (rear-axle arc lengths).
  std::optional<Blockage> blockage(const tiji::Corridor & corridor, double cs_from_m,
                                   double cs_to_m) const;

  /// True if a pose of `trajectory` from sample `from` on is blocked by the grid (footprint
  /// grown by margin_m).
  bool blocked(const kinematics::Trajectory & trajectory, std::size_t from, double margin_m) const;

  /// An escape from `start` (rear axle at corridor arc length start_cs_m) around `block` to
  /// the lane stretch [goal_cs_m, goal_cs_m + stretch_m], every state checked against the
  /// grid and kept within left_m / right_m of the corridor centre line. Times the solve.
  escape::EscapeResult plan_escape(const kinematics::State & start, const tiji::Corridor & corridor,
                                   double start_cs_m, double goal_cs_m, double stretch_m);

  const SensorLayerParams & params() const { return params_; }
  int scans() const { return scans_; }
  /// Wall time of each escape solve [ms].
  const std::vector<double> & escape_times_ms() const { return escape_ms_; }
  std::size_t occupied_cells() const { return grid_.occupied_cells(); }

private:
  bool pose_blocked(double x_m, double y_m, double theta_rad, double margin_m) const;

  kinematics::CarParams car_;
  kinematics::Footprint body_;
  SensorLayerParams params_;
  std::vector<sensing::Shape> world_;
  sensing::RangeSensor sensor_;
  occupancy::OccupancyGrid grid_;
  escape::KinodynamicPlanner planner_;
  std::mt19937 rng_;
  double next_scan_s_{-1e300};
  int scans_{0};
  std::vector<double> escape_ms_;
};

}  // namespace coopnav::vehicle

#endif  // COOPNAV__VEHICLE__SENSOR_LAYER_HPP_
