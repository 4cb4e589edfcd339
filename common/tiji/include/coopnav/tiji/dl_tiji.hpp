#ifndef COOPNAV__TIJI__DL_TIJI_HPP_
#define COOPNAV__TIJI__DL_TIJI_HPP_

#include <vector>

#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/tiji/corridor.hpp"
#include "coopnav/tiji/tiji.hpp"

namespace coopnav::tiji
{

/// \brief One piece of a piecewise (split) solution: Tiji from `start` to `goal`.
struct Piece
{
  State start;            ///< the actual end of the previous piece (pieces are chained)
  State goal;             ///< split state on the itinerary, or the overall goal for the last piece
  double t_offset_s{0.0}; ///< time of `start` from the beginning of the whole trajectory [s]
  Result result;          ///< p_k, t_g of the piece, its success and its samples
};

/// \brief What DL-Tiji returns (thesis Alg. 4): the piecewise control {p_1..p_k} and the
/// concatenated trajectory. success = every piece reached its goal and the whole footprint
/// stays inside the corridor at every sample. When false, the attempt returned is the one
/// that stays inside the corridor and ends closest to the goal (or, if none stays inside,
/// the closest one), so that the caller can still execute or inspect it.
struct DlResult
{
  bool success{false};
  bool inside_corridor{false};  ///< footprint inside the lane at every sample
  bool complete{true};          ///< the trajectory reaches t_g (false: a split attempt stopped
                                ///< at its first failed piece; never returned at top level)
  int n_used{1};                ///< n of Alg. 3 that gave the answer; 1 = plain Tiji, no split
  int iterations{0};            ///< Tiji iterations summed over every attempt
  double cost{0.0};             ///< J of the final state w.r.t. the overall goal (default weights)
  State final_state;
  std::vector<Piece> pieces;
  Trajectory trajectory;        ///< all pieces back to back, times from 0
};

/// \brief True if the footprint stays inside the corridor at every sample of the trajectory.
/// `s_start_m` is the arc length of the first sample's rear axle (a hint for the search).
bool inside_corridor(const Trajectory & trajectory, const Corridor & corridor,
                     const kinematics::Footprint & footprint, double s_start_m, double margin_m);

/// \brief DL-Tiji (thesis §5.2.3, Algorithms 2-4): Tiji, then n-split Tiji for n = 2, 3, ...,
/// split_max while the trajectory leaves the road or fails.
///
/// Departures from the thesis, on purpose:
/// - Each piece starts from the actual end state of the previous one (not from the nominal
///   split state), so the piecewise control is continuous and executable as is.
/// - Split states lie on the centreline at equal arc-length intervals, heading from the
///   corridor, phi = atan(L kappa), speed and time taken from the unsplit attempt (speed capped
///   by the lateral-acceleration limit); their v and phi are matched to a looser tolerance.
/// - A failed (not only a colliding) Tiji is split too: shorter pieces converge more easily.
/// Const methods are thread-safe.
class DlSolver
{
public:
  explicit DlSolver(Solver solver);

  /// Solves `problem` along `corridor`; the start and goal arc lengths are found by projection.
  DlResult solve(const Problem & problem, const Corridor & corridor) const;
  /// Same, with the arc lengths of start and goal given.
  DlResult solve(const Problem & problem, const Corridor & corridor, double s_start_m,
                 double s_goal_m) const;

  const Solver & solver() const { return solver_; }

private:
  DlResult split_solve(const Problem & problem, const Corridor & corridor, double s_start_m,
                       double s_goal_m, int n, int depth, const Weights & goal_weights,
                       const Result * unsplit) const;

  Solver solver_;
  kinematics::Footprint footprint_;
};

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__DL_TIJI_HPP_
