#ifndef COOPNAV__TRAFFIC__OWNERSHIP_TABLE_HPP_
#define COOPNAV__TRAFFIC__OWNERSHIP_TABLE_HPP_

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "coopnav/wire/messages.hpp"

namespace coopnav::traffic
{

/// Who owns which crossroad, as the owners' heartbeats (CrossroadOwnership) tell it. A vehicle
/// takes orders and slots for a crossroad only from its current owner (docs/ARCHITECTURE.md,
/// "Protocol invariants"): an order from anybody else is rejected, and a crossroad whose
/// owner's lease has lapsed has no owner, so a car holds its stop line there.
///
/// A claim on a crossroad is the latest heartbeat of its owner naming it; it lasts until
/// stamp + lease_s. A later heartbeat of the same owner that no longer names the crossroad
/// withdraws the claim. Another owner's claim replaces it once it has lapsed (a standby taking
/// over a silent owner's crossroads) or if that owner's id is higher: while two claims hold,
/// the crossroad is the higher id's. Standbys have the higher ids, so an owner back from a
/// stall, still claiming what a standby took over meanwhile, is not taken back by anybody
/// (and gives the crossroads up itself once it hears the standby).
///
/// Only the fleet's configured owners count: a higher id wins a contested crossroad, so a
/// peer claiming crossroads under any id it likes would otherwise take them from every owner.
class OwnershipTable
{
public:
  /// What update() made of a heartbeat.
  enum class Heard
  {
    Taken,
    Stale,    ///< not newer, by seq, than the last one of its owner (late, duplicated, replayed)
    Foreign,  ///< from an id that is no configured owner
  };

  /// `owners`: the configured owner ids are 0 .. owners - 1 (fleet.infrastructure +
  /// fleet.standby_owners). 0 takes every id (a table under test alone).
  explicit OwnershipTable(std::uint32_t owners = 0) : owners_(owners) {}

  /// Takes one heartbeat; nothing changes unless it is Taken.
  Heard update(const wire::CrossroadOwnership & heartbeat);

  /// The owner of `crossroad` at `now_s`, if a claim on it holds then.
  std::optional<std::uint32_t> owner_of(std::uint32_t crossroad, double now_s) const;

  /// True when `owner` holds the claim on `crossroad` at `now_s`.
  bool owns(std::uint32_t owner, std::uint32_t crossroad, double now_s) const
  {
    return owner_of(crossroad, now_s) == owner;
  }

  std::size_t crossroads_known() const { return claims_.size(); }

  /// The latest claim taken on a crossroad, held or lapsed.
  struct Claim
  {
    std::uint32_t owner{0};
    double stamp_s{0.0};
    double expires_s{0.0};
  };
  /// The claim on `crossroad` whether it holds or not (to say why an order was refused), or
  /// nullopt if no heartbeat ever named it.
  std::optional<Claim> claim_on(std::uint32_t crossroad) const;

  /// Whether `owner`'s latest heartbeat lists `vehicle` among those it hears; nullopt if no
  /// heartbeat of that owner arrived yet.
  std::optional<bool> hears(std::uint32_t owner, std::uint32_t vehicle) const;

  /// True when the latest heartbeat of some owner, within its lease at `now_s`, lists
  /// `vehicle` among those it hears: the vehicle is alive, whether or not we hear it.
  bool heard_by_an_owner(std::uint32_t vehicle, double now_s) const;

private:
  struct Hearing
  {
    std::vector<std::uint32_t> vehicles;  // ascending
    double expires_s{0.0};                // the heartbeat's stamp + lease
  };

  std::uint32_t owners_;
  std::map<std::uint32_t, Claim> claims_;            // by crossroad
  std::map<std::uint32_t, std::uint64_t> last_seq_;  // by owner
  std::map<std::uint32_t, Hearing> heard_;            // by owner
};

}  // namespace coopnav::traffic

#endif  // COOPNAV__TRAFFIC__OWNERSHIP_TABLE_HPP_
