#ifndef COOPNAV__VEHICLE__PLATOONING_HPP_
#define COOPNAV__VEHICLE__PLATOONING_HPP_

#include <cstdint>
#include <optional>
#include <set>
#include <vector>

#include "coopnav/wire/messages.hpp"

namespace coopnav::vehicle
{

struct PlatoonParams
{
  double join_gap_m{25.0};   ///< bumper gap below which a follower asks to join the car ahead
  double leave_gap_m{40.0};  ///< ... and above which it leaves (hysteresis)
  double retry_s{1.0};       ///< an unanswered join request is repeated after this
};

/// The car directly ahead in our lane, as pilot surveillance sees it.
struct CarAhead
{
  std::uint32_t id{0};
  double gap_m{0.0};             ///< bumper to bumper along our itinerary
  bool agent{true};              ///< dynamic obstacles never platoon
  bool same_next_lane{true};     ///< its route continues where ours does
  std::uint32_t platoon_id{wire::kNone};  ///< from its last state
};

/// Pilot surveillance's platoon membership of one vehicle (thesis §5.4.3), without the
/// middleware: the join handshake with the car ahead, leaving when the routes diverge or the
/// gap opens, and merging (a leader that joins brings its followers, who adopt the new
/// platoon id from their leader's state). A lost message only delays a join: until the
/// car ahead accepts, the follower stays Free and car-follows.
class Platooning
{
public:
  Platooning(std::uint32_t self_id, bool agent, PlatoonParams params = {});

  /// Once per control step, with the car ahead in our lane (nullopt: none in range).
  void update(const std::optional<CarAhead> & ahead, double now_s);
  void on_message(const wire::PlatoonMessage & msg, double now_s);
  /// Our vehicle reached its goal: leave, and tell followers.
  void end(double now_s);
  std::vector<wire::PlatoonMessage> take_outgoing();

  bool following() const { return leader_id_ != wire::kNone; }
  std::uint32_t leader_id() const { return leader_id_; }
  /// The platoon we are in (as follower or leader), or kNone.
  std::uint32_t platoon_id() const;
  const std::set<std::uint32_t> & followers() const { return followers_; }

  int joins() const { return joins_; }    ///< platoon coordinations (accepted joins)
  int merges() const { return merges_; }  ///< joins that brought our own followers along
  double time_following_s(double now_s) const;

private:
  wire::PlatoonMessage message(wire::PlatoonEvent event, std::uint32_t target, double now_s);
  void leave(double now_s);

  std::uint32_t self_;
  bool agent_;
  PlatoonParams params_;
  std::uint32_t leader_id_{wire::kNone};
  std::uint32_t joined_platoon_{wire::kNone};
  std::uint32_t requested_{wire::kNone};
  double requested_s_{-1e300};
  double joined_s_{0.0};
  double time_following_s_{0.0};
  std::set<std::uint32_t> followers_;
  std::vector<wire::PlatoonMessage> outgoing_;
  std::uint64_t seq_{0};
  int joins_{0};
  int merges_{0};
  bool ended_{false};
};

}  // namespace coopnav::vehicle

#endif  // COOPNAV__VEHICLE__PLATOONING_HPP_
