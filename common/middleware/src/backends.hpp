#ifndef COOPNAV__MIDDLEWARE__BACKENDS_HPP_
#define COOPNAV__MIDDLEWARE__BACKENDS_HPP_

// Private: the two vendor backends' entry points. Each is defined in its own library, the
// only two that include a vendor header (coopnav_mw_fastdds, coopnav_mw_cyclonedds).

#include "coopnav/middleware/make_participant.hpp"

namespace coopnav::mw
{

/// deploy/dds/fastdds.xml and deploy/dds/cyclonedds.xml as built into the binary; selected
/// by the configuration value kBuiltinProfile.
extern const char* const kBuiltinFastddsProfiles;
extern const char* const kBuiltinCycloneddsConfig;

ParticipantPtr make_fastdds_participant(const ParticipantConfig& config);
ParticipantPtr make_cyclonedds_participant(const ParticipantConfig& config);

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__BACKENDS_HPP_
