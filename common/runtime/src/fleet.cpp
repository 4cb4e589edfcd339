#include "coopnav/runtime/fleet.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coopnav/runtime/process.hpp"

namespace coopnav::runtime
{
namespace
{

// Defaults of vehicle::OnboardParams (runtime cannot see the vehicle library: keep them equal).
constexpr double kPlanBrakeFraction = 0.8;
constexpr double kStopMarginM = 1.0;   // vehicle::OnboardParams::stop_margin_m
constexpr double kLongestStepS = 0.2;  // the vehicle process's longest control step

}  // namespace

std::uint32_t owner_id_count(const config::Config & cfg)
{
  return static_cast<std::uint32_t>(cfg.get_int("fleet.infrastructure") + cfg.get_int("fleet.standby_owners"));
}

Fleet load_fleet(const config::Config & cfg)
{
  Fleet fleet;
  try {
    // Stop lines and clearing points are laid out for the configured car (its body and
    // tightest turn), so that one standing at its line is clear of the others' sweeps.
    map::StopLineParams lines;
    lines.car_length_m = cfg.get_double("vehicle.length_m");
    lines.car_width_m = cfg.get_double("vehicle.width_m");
    lines.wheelbase_m = cfg.get_double("vehicle.wheelbase_m");
    lines.max_steer_rad = cfg.get_double("vehicle.phi_max_rad");
    fleet.city = std::make_unique<map::CityMap>(map::load_city(cfg.get_string("map"), lines));
  } catch (const map::MapError & e) {
    throw config::ConfigError(std::string("map: ") + e.what());
  }
  scenario::ScenarioParams p;
  p.vehicles = static_cast<int>(cfg.get_int("fleet.vehicles"));
  p.dynamic_ratio = cfg.get_double("fleet.dynamic_ratio");
  p.seed = static_cast<std::uint64_t>(cfg.get_int("fleet.seed"));
  p.start_spacing_s = cfg.get_double("fleet.departure_spacing_s");
  p.min_route_m = cfg.get_double("fleet.min_route_m");
  p.max_route_m = cfg.get_double("fleet.max_route_m");
  p.v_max_mps = cfg.get_double("vehicle.v_max_mps");
  p.dynamic_speed_fraction = cfg.get_double("fleet.dynamic_speed_fraction");
  const auto pins = cfg.get_strings("fleet.trips");
  for (std::size_t i = 0; i < pins.size(); ++i) {
    try {
      p.pinned_routes.push_back(scenario::parse_node_path(pins[i]));
    } catch (const scenario::ScenarioError & e) {
      throw config::ConfigError("fleet.trips[" + std::to_string(i) + "] '" + pins[i] +
                                "': " + e.what());
    }
  }
  try {
    fleet.trips = scenario::make_trips(*fleet.city, p);
  } catch (const scenario::ScenarioError & e) {
    // Messages that already name their key (fleet.vehicles, fleet.trips[i]) are kept as they are.
    const std::string what = e.what();
    throw config::ConfigError(what.rfind("fleet.", 0) == 0 ? what : "fleet: " + what);
  }
  scenario::ObstacleParams o;
  o.count = static_cast<int>(cfg.get_int("obstacles.count"));
  o.seed = static_cast<std::uint64_t>(cfg.get_int("fleet.seed"));
  o.length_m = cfg.get_double("obstacles.length_m");
  o.width_m = cfg.get_double("obstacles.width_m");
  o.lateral_offset_m = cfg.get_double("obstacles.lateral_offset_m");
  o.clear_of_crossroads_m = cfg.get_double("obstacles.clear_of_crossroads_m");
  o.closures = static_cast<int>(cfg.get_int("obstacles.closures"));
  o.closure_inset_m = cfg.get_double("obstacles.closure_inset_m");
  // A car decides whether it may enter a crossroad when its front (where the sensor is) is
  // its braking distance before its stop point (at the stop laws' share of a_max,
  // vehicle::OnboardParams::plan_brake_fraction, plus Onboard's 2 m margin and a control
  // step of up to 0.2 s), which is stop_margin_m (1 m) before the stop line; a barrier past
  // the crossroad must be in sensor range from a scan period's travel before that.
  const double v = cfg.get_double("vehicle.v_max_mps");
  const double decide_m = v * v / (2.0 * kPlanBrakeFraction * cfg.get_double("vehicle.a_max_mps2")) +
                          2.0 + kLongestStepS * v + kStopMarginM + v / cfg.get_double("sensor.rate_hz");
  o.closure_sight_m = cfg.get_double("sensor.range_m") - decide_m;
  if (o.closures > 0 && o.closure_sight_m <= 0.0) {
    throw config::ConfigError(
      "obstacles.closures: a car must see a barrier past a crossroad before it decides to enter, " +
      std::to_string(static_cast<int>(std::ceil(decide_m))) + " m before it at top speed; sensor.range_m " +
      std::to_string(static_cast<int>(cfg.get_double("sensor.range_m"))) +
      " sees no further (a 50 m sensor leaves 11.75 m for the crossroad with the default car)");
  }
  try {
    fleet.obstacles = scenario::place_obstacles(*fleet.city, o, fleet.trips);
  } catch (const scenario::ScenarioError & e) {
    throw config::ConfigError(e.what());
  }
  return fleet;
}

SimTicker::SimTicker(const core::SimClock & clock, double rate_hz, double phase)
: clock_(clock), period_s_(1.0 / rate_hz),
  next_s_((std::ceil(clock.now_s() * rate_hz - phase) + phase) / rate_hz)
{
  if (!(phase >= 0.0 && phase < 1.0)) {
    throw std::invalid_argument("SimTicker: phase " + std::to_string(phase) + " is not in [0, 1)");
  }
}

std::chrono::steady_clock::time_point SimTicker::catch_up()
{
  const double now = clock_.now_s();
  if (now > next_s_ + period_s_) {
    const auto behind = static_cast<std::uint64_t>((now - next_s_) / period_s_);
    // The skipped ticks are due at next_s_ + i * period_s_, i < behind; those before sim
    // time 0 belong to the start-up.
    const auto before_start =
      next_s_ >= 0.0 ? std::uint64_t{0}
                     : std::min(behind, static_cast<std::uint64_t>(std::ceil(-next_s_ / period_s_ - 1e-9)));
    missed_before_start_ += before_start;
    missed_ += behind - before_start;
    if (misses_.size() < kMaxMissesKept) {
      misses_.push_back({next_s_, behind});
    }
    next_s_ += static_cast<double>(behind) * period_s_;
  }
  const auto wait = clock_.wall_at(next_s_) - std::chrono::system_clock::now();
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(wait);
}

double SimTicker::next()
{
  sleep_until(catch_up());
  const double t = next_s_;
  next_s_ += period_s_;
  return t;
}

std::optional<double> SimTicker::next_or(mw::Wakeup & wakeup)
{
  if (sleep_until(catch_up(), wakeup)) {
    return std::nullopt;
  }
  const double t = next_s_;
  next_s_ += period_s_;
  return t;
}

void write_output(const config::Config & cfg, const std::string & relative_path,
                  const nlohmann::json & j)
{
  const std::string out_dir = cfg.get_string("run.out_dir");
  if (out_dir.empty()) {
    return;
  }
  const std::filesystem::path path = std::filesystem::path(out_dir) / relative_path;
  std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::ofstream(tmp) << j.dump(2) << "\n";
  std::filesystem::rename(tmp, path);  // readers never see half a file
}

}  // namespace coopnav::runtime
