#include "coopnav/escape/kinodynamic_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "coopnav/core/angles.hpp"

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace coopnav::escape
{
namespace
{

// The pose is (x, y, theta) with theta unwrapped, within half a turn of the start's: an escape
// never turns further, and a plain interval keeps every heading in bounds wherever the lane
// points (an SE2 space's SO2 heading tripped OMPL's bounds assertion near +-pi, on lanes
// heading west).
kinematics::State to_state(const ob::State * s)
{
  const auto * cs = s->as<ob::CompoundState>();
  const auto * pose = cs->as<ob::RealVectorStateSpace::StateType>(0);
  const auto * rv = cs->as<ob::RealVectorStateSpace::StateType>(1);
  return {pose->values[0], pose->values[1], pose->values[2], rv->values[0], rv->values[1]};
}

void from_state(const kinematics::State & k, ob::State * s)
{
  auto * cs = s->as<ob::CompoundState>();
  auto * pose = cs->as<ob::RealVectorStateSpace::StateType>(0);
  auto * rv = cs->as<ob::RealVectorStateSpace::StateType>(1);
  pose->values[0] = k.x_m;
  pose->values[1] = k.y_m;
  pose->values[2] = k.theta_rad;
  rv->values[0] = k.phi_rad;
  rv->values[1] = k.v_mps;
}

// Goal region: position, heading and speed within tolerance; distance normalised so that the
// region is distanceGoal <= 1.
class CarGoal : public ob::GoalSampleableRegion
{
public:
  CarGoal(const ob::SpaceInformationPtr & si, const kinematics::State & goal, double along_m,
          const EscapeParams & p, const kinematics::CarParams & car)
  : ob::GoalSampleableRegion(si), goal_(goal), along_m_(std::max(0.0, along_m)), p_(p), car_(car)
  {
    setThreshold(1.0);
  }

  // The region is the stretch [0, along_m] ahead of the goal along its heading, widened by
  // the position tolerance; the distance is the largest of the normalised position, heading
  // and speed errors (<= 1 inside). The heading must be within tolerance also once the
  // steering is centred: the MDL takes over from the end state, and an escape that ended
  // heading 0.16 rad off with 0.4 rad of steering at 7.5 m/s turned 0.4 rad further, into the
  // opposite lane, before any plan could straighten it.
  double distanceGoal(const ob::State * st) const override
  {
    const kinematics::State s = to_state(st);
    const double c = std::cos(goal_.theta_rad);
    const double n = std::sin(goal_.theta_rad);
    const double dx = s.x_m - goal_.x_m;
    const double dy = s.y_m - goal_.y_m;
    const double lon = dx * c + dy * n;
    const double lat = -dx * n + dy * c;
    const double lon_error = lon < 0.0 ? -lon : std::max(0.0, lon - along_m_);
    const double dp = std::hypot(lon_error, lat) / p_.goal_position_tolerance_m;
    const double settled = s.theta_rad + kinematics::heading_change_to_centre_steering_rad(s, car_);
    const double dh = std::max(std::abs(core::angle_diff(s.theta_rad, goal_.theta_rad)),
                               std::abs(core::angle_diff(settled, goal_.theta_rad))) /
                      p_.goal_heading_tolerance_rad;
    const double dv = std::abs(s.v_mps - goal_.v_mps) / p_.goal_speed_tolerance_mps;
    return std::max({dp, dh, dv});
  }

  void sampleGoal(ob::State * st) const override
  {
    kinematics::State g = goal_;
    const double d = along_m_ > 0.0 ? rng_.uniformReal(0.0, along_m_) : 0.0;
    g.x_m += d * std::cos(goal_.theta_rad);
    g.y_m += d * std::sin(goal_.theta_rad);
    from_state(g, st);
  }
  unsigned int maxSampleCount() const override
  {
    return along_m_ > 0.0 ? std::numeric_limits<unsigned int>::max() : 1;
  }

private:
  kinematics::State goal_;
  double along_m_;
  EscapeParams p_;
  kinematics::CarParams car_;
  mutable ompl::RNG rng_;
};

}  // namespace

KinodynamicPlanner::KinodynamicPlanner(kinematics::CarParams car, EscapeParams params)
: car_(car), params_(params)
{
}

void KinodynamicPlanner::set_seed(unsigned long seed) { ompl::RNG::setSeed(seed); }

EscapeResult KinodynamicPlanner::solve(const EscapeProblem & problem) const
{
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto se2 = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds xy(3);
  xy.setLow(0, problem.x_min_m);
  xy.setHigh(0, problem.x_max_m);
  xy.setLow(1, problem.y_min_m);
  xy.setHigh(1, problem.y_max_m);
  xy.setLow(2, problem.start.theta_rad - core::kPi);
  xy.setHigh(2, problem.start.theta_rad + core::kPi);
  se2->setBounds(xy);
  auto pv = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds pvb(2);
  pvb.setLow(0, -car_.phi_max_rad);
  pvb.setHigh(0, car_.phi_max_rad);
  pvb.setLow(1, 0.0);
  pvb.setHigh(1, car_.v_max_mps);
  pv->setBounds(pvb);
  // Weights of the metric used for nearest neighbours: 1 m ~ 1 rad ~ 0.1 rad steer ~ 1 m/s.
  ob::StateSpacePtr space = se2 + pv;
  auto * compound = space->as<ob::CompoundStateSpace>();
  compound->setSubspaceWeight(0, 1.0);
  compound->setSubspaceWeight(1, 0.5);

  auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 2);
  ob::RealVectorBounds cb(2);
  cb.setLow(0, -car_.a_max_mps2);
  cb.setHigh(0, car_.a_max_mps2);
  cb.setLow(1, -car_.zeta_max_radps);
  cb.setHigh(1, car_.zeta_max_radps);
  cspace->setBounds(cb);

  oc::SimpleSetup ss(cspace);
  const oc::SpaceInformationPtr & si = ss.getSpaceInformation();
  const kinematics::CarParams car = car_;
  const int substeps = params_.integration_substeps;
  ss.setStatePropagator([car, substeps](const ob::State * from, const oc::Control * c,
                                        double duration, ob::State * to) {
    const double * u = c->as<oc::RealVectorControlSpace::ControlType>()->values;
    const kinematics::State s = to_state(from);
    const kinematics::Control applied =
      kinematics::admissible_control(s, {u[0], u[1]}, duration, car);
    kinematics::State n = kinematics::integrate(s, applied, duration, substeps, car);
    from_state(n, to);
  });
  const auto is_valid = problem.is_valid;
  ss.setStateValidityChecker([si_raw = si.get(), is_valid](const ob::State * st) {
    if (!si_raw->satisfiesBounds(st)) {
      return false;
    }
    const kinematics::State s = to_state(st);
    return !is_valid || is_valid(s.x_m, s.y_m, s.theta_rad);
  });
  const auto k = static_cast<unsigned>(std::max(1, params_.control_samples));
  si->setDirectedControlSamplerAllocator([k](const oc::SpaceInformation * info) {
    return std::make_shared<oc::SimpleDirectedControlSampler>(info, k);
  });
  si->setPropagationStepSize(params_.propagation_step_s);
  si->setMinMaxControlDuration(static_cast<unsigned>(params_.min_control_steps),
                               static_cast<unsigned>(params_.max_control_steps));

  // The goal heading unwrapped next to the start's.
  kinematics::State goal = problem.goal;
  goal.theta_rad = problem.start.theta_rad + core::angle_diff(goal.theta_rad, problem.start.theta_rad);
  ob::ScopedState<> start(space);
  from_state(problem.start, start.get());
  ss.setStartState(start);
  ss.setGoal(std::make_shared<CarGoal>(si, goal, problem.goal_along_m, params_, car_));

  if (params_.planner == PlannerType::kSst) {
    auto planner = std::make_shared<oc::SST>(si);
    planner->setGoalBias(params_.goal_bias);
    ss.setPlanner(planner);
  } else {
    auto planner = std::make_shared<oc::RRT>(si);
    planner->setGoalBias(params_.goal_bias);
    ss.setPlanner(planner);
  }

  EscapeResult result;
  // Stop at the first exact solution: an escape is needed now, not optimal (the MDL takes over
  // from its end state). Measured: OMPL 1.5's SST hands its solution to the problem definition
  // only when solve() returns, so it still spends the whole budget; RRT stops early.
  ss.setup();
  const ob::PlannerStatus status = ss.solve(ob::plannerOrTerminationCondition(
    ob::timedPlannerTerminationCondition(params_.solve_time_s),
    ob::exactSolnPlannerTerminationCondition(ss.getProblemDefinition())));
  if (status != ob::PlannerStatus::EXACT_SOLUTION && status != ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    return result;
  }
  result.success = status == ob::PlannerStatus::EXACT_SOLUTION;
  result.approximate = !result.success;
  const oc::PathControl & path = ss.getSolutionPath();

  // Re-simulate the path with the planner's own propagation, recording the applied controls.
  const double h = params_.propagation_step_s;
  kinematics::State s = to_state(path.getState(0));
  double t = 0.0;
  for (std::size_t i = 0; i < path.getControlCount(); ++i) {
    const double * u = path.getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values;
    const int steps = static_cast<int>(std::lround(path.getControlDuration(i) / h));
    for (int k = 0; k < steps; ++k) {
      const kinematics::Control applied = kinematics::admissible_control(s, {u[0], u[1]}, h, car_);
      result.trajectory.push_back({t, s, applied});
      s = kinematics::integrate(s, applied, h, substeps, car_);
      t += h;
    }
  }
  result.trajectory.push_back({t, s, kinematics::Control{}});
  ob::ScopedState<> end(space);
  from_state(s, end.get());
  result.goal_distance = ss.getGoal()->as<CarGoal>()->distanceGoal(end.get());
  return result;
}

}  // namespace coopnav::escape
