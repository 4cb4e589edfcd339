#include "coopnav/traffic/ownership_table.hpp"

#include <algorithm>

namespace coopnav::traffic
{

OwnershipTable::Heard OwnershipTable::update(const wire::CrossroadOwnership & heartbeat)
{
  if (owners_ != 0 && heartbeat.owner_id >= owners_) {
    return Heard::Foreign;
  }
  const auto last = last_seq_.find(heartbeat.owner_id);
  if (last != last_seq_.end() && heartbeat.seq <= last->second) {
    return Heard::Stale;
  }
  last_seq_[heartbeat.owner_id] = heartbeat.seq;
  const double expires_s = heartbeat.stamp_s + std::max(0.0, heartbeat.lease_s);
  auto & heard = heard_[heartbeat.owner_id];
  heard = Hearing{heartbeat.heard, expires_s};
  // An owner lists them ascending; not trusted to.
  std::sort(heard.vehicles.begin(), heard.vehicles.end());
  // Sorted once: every car takes two heartbeats a second per owner, each naming a few hundred
  // crossroads, and a linear search per claim was 0.3 % of a 100-car fleet's CPU (session 36).
  std::vector<std::uint32_t> named = heartbeat.crossroads;
  std::sort(named.begin(), named.end());
  for (auto it = claims_.begin(); it != claims_.end();) {
    const bool withdrawn = it->second.owner == heartbeat.owner_id &&
                           !std::binary_search(named.begin(), named.end(), it->first);
    it = withdrawn ? claims_.erase(it) : std::next(it);
  }
  for (const auto crossroad : heartbeat.crossroads) {
    auto [it, fresh] = claims_.try_emplace(crossroad, Claim{heartbeat.owner_id, heartbeat.stamp_s, expires_s});
    if (!fresh && (it->second.owner == heartbeat.owner_id || heartbeat.owner_id > it->second.owner ||
                   heartbeat.stamp_s > it->second.expires_s)) {
      it->second = Claim{heartbeat.owner_id, heartbeat.stamp_s, expires_s};
    }
  }
  return Heard::Taken;
}

std::optional<bool> OwnershipTable::hears(std::uint32_t owner, std::uint32_t vehicle) const
{
  const auto it = heard_.find(owner);
  if (it == heard_.end()) {
    return std::nullopt;
  }
  return std::binary_search(it->second.vehicles.begin(), it->second.vehicles.end(), vehicle);
}

bool OwnershipTable::heard_by_an_owner(std::uint32_t vehicle, double now_s) const
{
  return std::any_of(heard_.begin(), heard_.end(), [&](const auto & owner) {
    const Hearing & h = owner.second;
    return now_s <= h.expires_s && std::binary_search(h.vehicles.begin(), h.vehicles.end(), vehicle);
  });
}

std::optional<OwnershipTable::Claim> OwnershipTable::claim_on(std::uint32_t crossroad) const
{
  const auto it = claims_.find(crossroad);
  if (it == claims_.end()) {
    return std::nullopt;
  }
  return it->second;
}

std::optional<std::uint32_t> OwnershipTable::owner_of(std::uint32_t crossroad, double now_s) const
{
  const auto it = claims_.find(crossroad);
  if (it == claims_.end() || now_s > it->second.expires_s) {
    return std::nullopt;
  }
  return it->second.owner;
}

}  // namespace coopnav::traffic
