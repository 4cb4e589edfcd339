#ifndef COOPNAV__MIDDLEWARE__MAKE_PARTICIPANT_HPP_
#define COOPNAV__MIDDLEWARE__MAKE_PARTICIPANT_HPP_

#include <stdexcept>
#include <string>

#include "coopnav/middleware/fault.hpp"
#include "coopnav/middleware/participant.hpp"

namespace coopnav::mw
{

struct MiddlewareError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// Value of fastdds_profiles_file / cyclonedds_uri that selects the profiles built into
/// the binary (deploy/dds/*.xml at build time).
constexpr const char* kBuiltinProfile = "builtin";

struct ParticipantConfig
{
  Vendor vendor{Vendor::CycloneDds};
  int domain_id{0};
  std::string name;                  ///< participant name, e.g. "vehicle-7"
  /// Fast DDS XML profiles file (profile "coopnav_participant"); kBuiltinProfile; "" = vendor default
  std::string fastdds_profiles_file{kBuiltinProfile};
  /// Cyclone configuration as CYCLONEDDS_URI takes it; kBuiltinProfile; "" = vendor default
  std::string cyclonedds_uri{kBuiltinProfile};
  FaultConfig faults;
};

/// Creates a participant of the configured vendor, wrapped so that traffic is counted per
/// topic, invalid samples are refused on write and dropped on read, and faults are injected.
/// Both vendors are linked into every binary; nothing is rebuilt to switch.
/// \throws MiddlewareError naming the vendor and what failed (e.g. profiles file unreadable).
ParticipantPtr make_participant(const ParticipantConfig& config);

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__MAKE_PARTICIPANT_HPP_
