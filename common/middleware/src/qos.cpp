#include "coopnav/middleware/qos.hpp"

namespace coopnav::mw::qos
{

Qos periodic_state()
{
  Qos q;
  q.reliability = Reliability::BestEffort;
  q.durability = Durability::Volatile;
  q.depth = 1;
  // Vehicles publish at >= 5 Hz wall; 1 s without a sample is a silent vehicle.
  q.deadline_s = 1.0;
  // A killed process is detected within 2 s (liveliness works across vendors).
  q.liveliness_lease_s = 2.0;
  return q;
}

Qos coordination()
{
  Qos q;
  q.reliability = Reliability::Reliable;
  q.durability = Durability::Volatile;
  // Orders/ACKs per instance come seconds apart; 8 covers bursts (duplicates, retries).
  q.depth = 8;
  return q;
}

Qos latched()
{
  Qos q;
  q.reliability = Reliability::Reliable;
  q.durability = Durability::TransientLocal;
  q.depth = 1;
  return q;
}

}  // namespace coopnav::mw::qos
