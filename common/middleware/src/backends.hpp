#ifndef COOPNAV__MIDDLEWARE__BACKENDS_HPP_
#define COOPNAV__MIDDLEWARE__BACKENDS_HPP_

// Private: the two vendor backends' entry points. Each is defined in its own library, the
// only two that include a vendor header (coopnav_mw_fastdds, coopnav_mw_cyclonedds).

#include "coopnav/middleware/make_participant.hpp"

namespace coopnav::mw
{

ParticipantPtr make_fastdds_participant(const ParticipantConfig& config);
ParticipantPtr make_cyclonedds_participant(const ParticipantConfig& config);

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__BACKENDS_HPP_
