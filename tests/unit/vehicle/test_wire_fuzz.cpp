// Malformed and hostile wire samples (W7 item 5), without middleware: one agent and the owner
// of its crossroads drive a trip through each other's real handlers while seeded noise of
// every wire type the two read is thrown at both. Fields are drawn from values that break
// naive code (NaN, infinities, +-1e308, negative times, ids out of range, sequences past their
// bounds, enums out of range) and pass through the same gate as the middleware's readers
// (wire::is_valid) before they reach the handlers. What must hold: nothing throws, the car's
// state stays finite and within every bound of the model at every step, it never moves
// backwards, it enters no crossroad region without a slot from its owner, and once the noise
// stops (at three quarters of its itinerary) it still reaches its goal. 20 seeds, ~1 s.
//
// The noise never speaks as the owner or as the car itself: without DDS Security a sample's
// sender cannot be told from its id (docs/ARCHITECTURE.md, "Hostile peers"); that is what the
// security identities of W7 item 6 are for. Phantom vehicles, foreign owners, stale, replayed
// and impossible samples are all fair game.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/infrastructure/crossroad_owner.hpp"
#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::vehicle::test
{
namespace
{

constexpr double kDt = 0.05;
constexpr std::uint32_t kOwner = 0;

// Seeded values that break naive code, mixed with plausible ones so that some samples pass
// the gate and reach the handlers' own checks.
class Noise
{
public:
  Noise(std::uint64_t seed, std::uint32_t car, double now_s) : rng_(seed), car_(car), now_s_(now_s) {}

  void at(double now_s) { now_s_ = now_s; }
  bool chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

  double real()
  {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    switch (pick(10)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return chance(0.5) ? kInf : -kInf;
      case 2: return chance(0.5) ? 1e308 : -1e308;
      case 3: return chance(0.5) ? 0.0 : -0.0;
      case 4: return std::uniform_real_distribution<double>(-1e6, 1e6)(rng_);
      case 5: return now_s_ + std::uniform_real_distribution<double>(-120.0, 3600.0)(rng_);  // times
      default: return std::uniform_real_distribution<double>(-50.0, 300.0)(rng_);  // s, x, v
    }
  }
  std::uint32_t id()
  {
    std::uint32_t v = 0;
    switch (pick(4)) {
      case 0: v = wire::kNone; break;
      case 1: v = std::uniform_int_distribution<std::uint32_t>()(rng_); break;
      default: v = static_cast<std::uint32_t>(pick(20)); break;
    }
    return v;
  }
  // A vehicle id other than the car's (the noise does not speak as the car).
  std::uint32_t other_vehicle()
  {
    const std::uint32_t v = id();
    return v == car_ ? car_ + 1 : v;
  }
  // An owner id other than the real owner's.
  std::uint32_t foreign_owner()
  {
    const std::uint32_t o = id();
    return o == kOwner ? 7 : o;
  }
  std::uint64_t seq()
  {
    switch (pick(4)) {
      case 0: return 0;
      case 1: return std::numeric_limits<std::uint64_t>::max();
      default: return static_cast<std::uint64_t>(pick(1000));
    }
  }
  template <class Enum>
  Enum enumeration(int valid)
  {
    return static_cast<Enum>(pick(valid + 3) - 1);  // -1 and two past the last
  }
  std::vector<std::uint32_t> ids(std::size_t max_n)
  {
    std::vector<std::uint32_t> out(static_cast<std::size_t>(pick(static_cast<int>(max_n))));
    for (auto & v : out) {
      v = chance(0.3) ? car_ : id();
    }
    return out;
  }

  wire::VehicleState state()
  {
    wire::VehicleState s;
    s.vehicle_id = other_vehicle();
    s.seq = seq();
    s.stamp_s = real();
    s.kind = enumeration<wire::VehicleKind>(2);
    s.state = enumeration<wire::LayerState>(5);
    s.x_m = real();
    s.y_m = real();
    s.theta_rad = real();
    s.phi_rad = real();
    s.v_mps = real();
    s.a_mps2 = real();
    s.tg_edge = id();
    s.route_index = id();
    s.s_m = real();
    s.itinerary_length_m = real();
    s.route_seq = id();
    s.crossroad_id = id();
    s.platoon_id = id();
    s.leader_id = chance(0.3) ? car_ : id();
    s.length_m = real();
    s.width_m = real();
    return s;
  }
  wire::RouteAnnouncement route()
  {
    wire::RouteAnnouncement r;
    r.vehicle_id = other_vehicle();
    r.route_seq = id();
    r.stamp_s = real();
    r.kind = enumeration<wire::VehicleKind>(2);
    r.start_node = id();
    r.goal_node = id();
    r.nodes = ids(40);
    r.edges = ids(40);
    for (int i = pick(6); i > 0; --i) {
      r.stretches.push_back({id(), id(), id(), real(), real(), real()});
    }
    r.length_m = real();
    r.v_max_mps = real();
    r.a_max_mps2 = real();
    r.vehicle_length_m = real();
    for (int i = pick(30); i > 0; --i) {
      r.speed_profile.push_back({real(), real(), real()});
    }
    return r;
  }
  wire::CoordinationOrder order()
  {
    wire::CoordinationOrder o;
    o.crossroad_id = id();
    o.owner_id = foreign_owner();
    o.order_seq = seq();
    o.stamp_s = real();
    o.ack_deadline_s = real();
    o.vehicles = ids(40);  // past the bound of 32 too
    return o;
  }
  wire::SlotAssignment slots()
  {
    wire::SlotAssignment a;
    a.crossroad_id = id();
    a.owner_id = foreign_owner();
    a.order_seq = seq();
    a.stamp_s = real();
    for (int i = pick(40); i > 0; --i) {
      wire::Slot s;
      s.vehicle_id = chance(0.5) ? car_ : id();
      s.rank = id();
      s.t_entry_s = real();
      s.t_exit_s = real();
      s.x1_m = real();
      s.x2_m = real();
      s.v_entry_mps = real();
      s.dynamic_obstacle = chance(0.5);
      a.slots.push_back(s);
    }
    return a;
  }
  wire::PlatoonMessage platoon()
  {
    wire::PlatoonMessage m;
    m.sender_id = other_vehicle();
    m.seq = seq();
    m.stamp_s = real();
    m.event = enumeration<wire::PlatoonEvent>(5);
    m.platoon_id = id();
    m.leader_id = id();
    m.target_id = chance(0.5) ? car_ : id();
    m.desired_gap_m = real();
    m.members = ids(70);  // past the bound of 64 too
    return m;
  }
  wire::CrossroadOwnership ownership()
  {
    wire::CrossroadOwnership h;
    h.owner_id = foreign_owner();
    h.seq = seq();
    h.stamp_s = real();
    h.lease_s = real();
    h.crossroads = ids(20);
    return h;
  }
  wire::CoordinationAck ack()
  {
    wire::CoordinationAck a;
    a.vehicle_id = other_vehicle();
    a.crossroad_id = id();
    a.owner_id = chance(0.5) ? kOwner : id();
    a.order_seq = seq();
    a.stamp_s = real();
    a.accepted = chance(0.5);
    a.s_m = real();
    a.v_mps = real();
    return a;
  }
  wire::Release release()
  {
    wire::Release r;
    r.vehicle_id = other_vehicle();
    r.crossroad_id = id();
    r.owner_id = chance(0.5) ? kOwner : id();
    r.order_seq = seq();
    r.stamp_s = real();
    return r;
  }

private:
  std::mt19937_64 rng_;
  std::uint32_t car_;
  double now_s_;
};

struct FuzzCounts
{
  std::uint64_t generated{0};
  std::uint64_t passed_gate{0};
};

// The middleware's gate: an invalid sample is dropped (and counted) before any handler.
template <class T, class Handler>
void deliver(const T & sample, FuzzCounts & counts, Handler && handler)
{
  ++counts.generated;
  if (wire::is_valid(sample)) {
    ++counts.passed_gate;
    handler(sample);
  }
}

bool finite_state(const kinematics::State & c, double v)
{
  return std::isfinite(c.x_m) && std::isfinite(c.y_m) && std::isfinite(c.theta_rad) &&
         std::isfinite(c.phi_rad) && std::isfinite(v);
}

class WireFuzz : public ::testing::TestWithParam<std::uint64_t>
{
};

TEST_P(WireFuzz, HostileSamplesNeitherCrashNorMoveTheCar)
{
  const std::uint64_t seed = GetParam();
  const map::CityMap city = map::load_city("grid:3x3");
  scenario::ScenarioParams p;
  p.vehicles = 6;
  p.dynamic_ratio = 0.0;
  p.seed = seed;
  scenario::Trip trip = scenario::make_trips(city, p).front();
  trip.depart_s = 0.0;
  OnboardParams params;
  params.owners = 1;  // the fleet's configured owners: id 0 only
  Onboard car(city, trip, params);
  std::vector<std::uint32_t> crossroads;
  for (const auto & pass : car.itinerary().crossroads()) {
    crossroads.push_back(pass.node);
  }
  ASSERT_FALSE(crossroads.empty()) << "a trip through crossroads";
  infrastructure::CrossroadOwner owner(kOwner, crossroads, infrastructure::OwnerParams{});
  owner.on_route(car.route_message(0.0));

  Noise noise(seed, trip.vehicle_id, 0.0);
  FuzzCounts counts;
  const kinematics::CarParams & bounds = car.car_params();
  constexpr double kMaxS = 600.0;
  const double noise_until_m = 0.75 * car.itinerary().length_m();
  double last_s = car.s_m();
  double last_v = car.v_mps();
  bool granted = false;  // the real owner gave the car a slot for the crossroad ahead
  std::size_t next_pass = 0;
  int bound_violations = 0;
  for (int k = 0; k < static_cast<int>(kMaxS / kDt) && !car.ended(); ++k) {
    const double now = k * kDt;
    noise.at(now);
    if (car.s_m() < noise_until_m) {
      for (int n = noise.pick(6); n > 0; --n) {
        switch (noise.pick(9)) {
          case 0: deliver(noise.state(), counts, [&](const auto & s) { car.on_state(s, now); owner.on_state(s, now); }); break;
          case 1: deliver(noise.route(), counts, [&](const auto & r) { car.on_route(r); owner.on_route(r); }); break;
          case 2: deliver(noise.order(), counts, [&](const auto & o) { (void)car.on_order(o, now); }); break;
          case 3: deliver(noise.slots(), counts, [&](const auto & a) { car.on_slots(a, now); }); break;
          case 4: deliver(noise.platoon(), counts, [&](const auto & m) { car.on_platoon(m, now); }); break;
          case 5: deliver(noise.ownership(), counts, [&](const auto & h) { car.on_ownership(h); }); break;
          case 6: deliver(noise.ack(), counts, [&](const auto & a) { owner.on_ack(a, now); }); break;
          case 7: deliver(noise.release(), counts, [&](const auto & r) { owner.on_release(r); }); break;
          default: break;  // a quiet tick
        }
      }
    }
    // The real exchange, as the processes' loops do it.
    if (k % 20 == 0) {
      car.on_ownership(owner.heartbeat(now, 2.0));
    }
    if (car.departed()) {
      owner.on_state(car.state_message(now), now);
    }
    const auto out = owner.step(now);
    for (const auto & o : out.orders) {
      if (auto ack = car.on_order(o, now)) {
        owner.on_ack(*ack, now);
      }
    }
    for (const auto & a : out.slots) {
      car.on_slots(a, now);
      for (const auto & s : a.slots) {
        granted = granted || (s.vehicle_id == trip.vehicle_id && next_pass < crossroads.size() &&
                              a.crossroad_id == crossroads[next_pass]);
      }
    }
    ASSERT_NO_THROW(car.step(now, kDt));
    for (const auto & r : car.take_releases()) {
      owner.on_release(r);
    }
    (void)car.take_platoon_messages();
    const bool ok = kinematics::within_bounds(car.car_state(), car.last_control(), bounds, 1e-9) &&
                    std::abs(car.v_mps() - last_v) <= bounds.a_max_mps2 * kDt + 1e-9 &&
                    car.s_m() >= last_s - 1e-9;
    bound_violations += ok ? 0 : 1;
    ASSERT_TRUE(finite_state(car.car_state(), car.v_mps())) << "t=" << now;
    // Entering the next crossroad region only with a slot the real owner granted.
    if (next_pass < crossroads.size()) {
      const auto & pass = car.itinerary().crossroads()[next_pass];
      if (car.s_m() > pass.entry_s_m) {
        EXPECT_TRUE(granted) << "entered crossroad " << pass.node << " at t=" << now
                             << " without a slot from its owner";
        ++next_pass;
        granted = false;
      }
    }
    last_s = car.s_m();
    last_v = car.v_mps();
  }
  EXPECT_EQ(bound_violations, 0);
  EXPECT_TRUE(car.ended()) << "the car reaches its goal once the noise stops (s=" << car.s_m()
                           << " of " << car.itinerary().length_m() << " m)";
  EXPECT_GT(counts.generated, 500u);
  EXPECT_GT(counts.passed_gate, counts.generated / 10) << "the noise reaches the handlers too";
  EXPECT_LT(counts.passed_gate, counts.generated) << "and the gate refuses some";
  EXPECT_GT(car.counters().heartbeats_rejected, 0) << "heartbeats of no configured owner";
  std::printf("seed %llu: %llu hostile samples, %llu past the gate; orders rejected %d, slot "
              "tables rejected %d, heartbeats rejected %d; owner rejected %llu; trip %.1f s "
              "(free flow %.1f s)\n",
              static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(counts.generated),
              static_cast<unsigned long long>(counts.passed_gate),
              car.counters().orders_rejected,
              car.counters().slot_tables_rejected, car.counters().heartbeats_rejected,
              static_cast<unsigned long long>(owner.counters().rejected),
              car.arrival_s() - car.departure_s(), car.free_flow_s());
}

INSTANTIATE_TEST_SUITE_P(Seeds, WireFuzz, ::testing::Range<std::uint64_t>(1, 21));

}  // namespace
}  // namespace coopnav::vehicle::test
