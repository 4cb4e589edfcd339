#include "coopnav/middleware/vendor.hpp"

#include <stdexcept>

namespace coopnav::mw
{

Vendor parse_vendor(const std::string& name)
{
  if (name == "fastdds") {
    return Vendor::FastDds;
  }
  if (name == "cyclonedds") {
    return Vendor::CycloneDds;
  }
  throw std::invalid_argument("unknown DDS vendor '" + name + "' (valid: fastdds, cyclonedds)");
}

const char* to_string(Vendor v) { return v == Vendor::FastDds ? "fastdds" : "cyclonedds"; }

}  // namespace coopnav::mw
