#include <algorithm>
#include <cmath>
#include <limits>

#include "coopnav/conflict/conflict.hpp"

namespace coopnav::conflict
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr TimeWindow kNever{kInf, kInf};
}  // namespace

double non_return_point(double x1_m, double v_mps, double a_max_mps2)
{
  return x1_m - v_mps * v_mps / (2.0 * a_max_mps2);
}

TimeWindow occupancy_window(double s_m, double v_mps, double x1_m, double x2_m, double now_s)
{
  if (s_m >= x2_m) {
    return kNever;
  }
  if (v_mps <= 0.0) {
    return s_m >= x1_m ? TimeWindow{now_s, kInf} : kNever;
  }
  return {now_s + std::max(0.0, x1_m - s_m) / v_mps, now_s + (x2_m - s_m) / v_mps};
}

TimeWindow arrival_window(double s_m, double v_min_mps, double v_max_mps, double x1_m,
                          double x2_m, double now_s)
{
  if (s_m >= x2_m || v_max_mps <= 0.0) {
    return s_m >= x1_m && s_m < x2_m ? TimeWindow{now_s, kInf} : kNever;
  }
  const double enter = now_s + std::max(0.0, x1_m - s_m) / v_max_mps;
  const double exit = v_min_mps > 0.0 ? now_s + (x2_m - s_m) / v_min_mps : kInf;
  return {enter, exit};
}

double window_overlap_s(const TimeWindow & a, const TimeWindow & b)
{
  if (a.empty() || b.empty()) {
    return 0.0;
  }
  return std::max(0.0, std::min(a.exit_s, b.exit_s) - std::max(a.enter_s, b.enter_s));
}

bool windows_overlap(const TimeWindow & a, const TimeWindow & b, double margin_s)
{
  if (a.empty() || b.empty()) {
    return false;
  }
  return std::max(a.enter_s, b.enter_s) - 2.0 * margin_s < std::min(a.exit_s, b.exit_s);
}

}  // namespace coopnav::conflict
