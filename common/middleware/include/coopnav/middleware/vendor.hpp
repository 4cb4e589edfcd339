#ifndef COOPNAV__MIDDLEWARE__VENDOR_HPP_
#define COOPNAV__MIDDLEWARE__VENDOR_HPP_

#include <string>

namespace coopnav::mw
{

/// DDS implementation behind the middleware interface, chosen at run time.
enum class Vendor : int
{
  FastDds = 0,     ///< eProsima Fast DDS 2.9 (C++ API)
  CycloneDds = 1,  ///< Eclipse Cyclone DDS 0.10 (C API)
};

/// "fastdds" | "cyclonedds". Throws std::invalid_argument listing the valid names.
Vendor parse_vendor(const std::string& name);
const char* to_string(Vendor v);

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__VENDOR_HPP_
