#ifndef COOPNAV__PRIORITY__CROSSING_ORDER_HPP_
#define COOPNAV__PRIORITY__CROSSING_ORDER_HPP_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace coopnav::priority
{

/// A time interval during which the region is taken [s].
struct Interval
{
  double begin_s{0.0};
  double end_s{0.0};
};

/// A vehicle in the coordination list of one conflict region, as the owner sees it.
struct Candidate
{
  std::uint32_t id{0};
  bool dynamic_obstacle{false};  ///< does not obey: keeps its free window, goes first
  double t_free_s{0.0};          ///< earliest entry into the region its bounds allow
  double cross_free_s{0.0};      ///< time inside the region when entering at t_free
  double cross_from_rest_s{0.0}; ///< time inside when it had to stop before entering
  double rest_s{0.0};            ///< from the region exit to the goal at v_max
  /// The agent candidate directly ahead of this one in its lane: no order lets this one
  /// enter before that one (it cannot overtake it), whatever its own t_free says.
  std::optional<std::uint32_t> behind_id;
  /// When the regions this vehicle crosses in the same pass, right after this one, are taken
  /// (a crossroad it cannot wait before, decided with this one): its window avoids them too.
  std::vector<Interval> busy_also;
};

struct Params
{
  double gamma1{1.0};             ///< weight of max_k T_k (eq 5.35)
  double gamma2{1.0};             ///< weight of |chi|, the vehicles slowed down [s per vehicle]
  double gap_s{0.5};              ///< clearance between consecutive occupants
  double delay_tolerance_s{0.2};  ///< a later entry than this counts as slowed (in chi)
  /// Above this many agents the rest keep their arrival order behind the best permutation of
  /// the first ones (k! grows too fast; 7! = 5040 orders are evaluated in well under 1 ms).
  std::size_t max_permuted{7};
};

/// One vehicle's slot [t_entry, t_exit] in the chosen order sigma.
struct SlotPlan
{
  std::uint32_t id{0};
  std::uint32_t rank{0};  ///< position in sigma, 0 first
  double t_entry_s{0.0};
  double t_exit_s{0.0};
  bool delayed{false};    ///< in chi(sigma): enters later than it could
  bool dynamic_obstacle{false};
};

struct Decision
{
  std::vector<SlotPlan> slots;    ///< in sigma order
  double cost{0.0};               ///< Upsilon(sigma) = gamma1 max T + gamma2 |chi|
  std::size_t orders_evaluated{0};
};

/// Priority evaluation and interval calculation (thesis §5.4.2-5.4.3) for one region.
/// Dynamic obstacles keep their free windows and come first; every order sigma of the agents
/// is evaluated: each agent in turn enters at the earliest time >= its t_free at which the
/// region is free (of `busy`, of the vehicles before it and of its own busy_also, with gap_s
/// on both sides), and
/// T_k = exit + rest. The order of least Upsilon wins; ties keep the lower ids first. Orders
/// where an agent comes before the one it is behind_id of are not taken.
Decision choose_crossing_order(const std::vector<Candidate> & candidates,
                               const std::vector<Interval> & busy, const Params & params);

/// Earliest t >= t_min such that [t - gap, t + duration + gap] meets none of `busy`.
double earliest_free_entry(double t_min_s, double duration_s, const std::vector<Interval> & busy,
                           double gap_s);

}  // namespace coopnav::priority

#endif  // COOPNAV__PRIORITY__CROSSING_ORDER_HPP_
