#include "coopnav/tiji/corridor_builder.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::tiji
{

Corridor build_corridor(const core::Pose2 & start, const std::vector<Stretch> & stretches,
                        double lane_width_m, double step_m)
{
  std::vector<core::Vec2> pts{start.position};
  double x = start.position.x();
  double y = start.position.y();
  double th = start.heading_rad;
  for (const Stretch & st : stretches) {
    const int n = std::max(1, static_cast<int>(std::ceil(st.length_m / step_m)));
    const double ds = st.length_m / n;
    for (int i = 0; i < n; ++i) {
      // Exact arc of constant curvature over ds.
      const double dth = st.curvature_1pm * ds;
      if (std::abs(dth) < 1e-12) {
        x += ds * std::cos(th);
        y += ds * std::sin(th);
      } else {
        x += (std::sin(th + dth) - std::sin(th)) / st.curvature_1pm;
        y += (std::cos(th) - std::cos(th + dth)) / st.curvature_1pm;
      }
      th += dth;
      pts.emplace_back(x, y);
    }
  }
  return Corridor(std::move(pts), lane_width_m);
}

}  // namespace coopnav::tiji
