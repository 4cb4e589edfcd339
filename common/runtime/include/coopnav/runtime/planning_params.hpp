#ifndef COOPNAV__RUNTIME__PLANNING_PARAMS_HPP_
#define COOPNAV__RUNTIME__PLANNING_PARAMS_HPP_

#include "coopnav/config/config.hpp"
#include "coopnav/kinematics/car_params.hpp"
#include "coopnav/tiji/params.hpp"

namespace coopnav::runtime
{

/// The car model and bounds from the keys vehicle.* (same names as the fields).
kinematics::CarParams car_params(const config::Config & cfg);

/// Tiji, DL-Tiji and MDL goal selection from the keys tiji.* (same names as the fields).
tiji::Params tiji_params(const config::Config & cfg);

}  // namespace coopnav::runtime

#endif  // COOPNAV__RUNTIME__PLANNING_PARAMS_HPP_
