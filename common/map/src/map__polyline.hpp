// Private polyline helpers of coopnav_map.
#ifndef COOPNAV__MAP__SRC__MAP__POLYLINE_HPP_
#define COOPNAV__MAP__SRC__MAP__POLYLINE_HPP_

#include <vector>

#include "coopnav/core/types.hpp"

namespace coopnav::map::detail
{

using Polyline = std::vector<core::Vec2>;

double length(const Polyline & pts);
/// Drops points closer than `eps_m` to their predecessor (keeps the last point).
Polyline dedupe(const Polyline & pts, double eps_m = 1e-6);
/// The part of `pts` between arc lengths s0 <= s1 (clamped), end points interpolated.
Polyline trim(const Polyline & pts, double s0_m, double s1_m);
/// Offsets to the left by `d_m` (negative: right), mitred joins capped at 3 |d|.
Polyline offset_left(const Polyline & pts, double d_m);

}  // namespace coopnav::map::detail

#endif  // COOPNAV__MAP__SRC__MAP__POLYLINE_HPP_
