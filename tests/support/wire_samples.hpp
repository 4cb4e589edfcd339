#ifndef COOPNAV__TESTS__WIRE_SAMPLES_HPP_
#define COOPNAV__TESTS__WIRE_SAMPLES_HPP_

#include <cstdint>
#include <utility>
#include <vector>

#include "coopnav/wire/messages.hpp"

namespace coopnav::testing
{

/// An owner's heartbeat claiming `crossroads` for lease_s from stamp_s.
inline wire::CrossroadOwnership heartbeat(std::uint32_t owner, std::uint64_t seq, double stamp_s,
                                          std::vector<std::uint32_t> crossroads, double lease_s = 2.0)
{
  wire::CrossroadOwnership h;
  h.owner_id = owner;
  h.seq = seq;
  h.stamp_s = stamp_s;
  h.lease_s = lease_s;
  h.crossroads = std::move(crossroads);
  return h;
}

}  // namespace coopnav::testing

#endif  // COOPNAV__TESTS__WIRE_SAMPLES_HPP_
