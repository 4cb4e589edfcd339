#ifndef COOPNAV__SCENARIO__DRAW_HPP_
#define COOPNAV__SCENARIO__DRAW_HPP_

#include <cstddef>
#include <cstdint>
#include <random>

namespace coopnav::scenario
{

// std::uniform_*_distribution differ between standard libraries; every process of a fleet
// must draw the same scenario, so the mapping from the engine's bits is written out here.
class Draw
{
public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(engine_() % n); }
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

private:
  std::mt19937_64 engine_;
};

}  // namespace coopnav::scenario

#endif  // COOPNAV__SCENARIO__DRAW_HPP_
