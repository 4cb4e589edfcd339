#ifndef COOPNAV__MIDDLEWARE__QOS_HPP_
#define COOPNAV__MIDDLEWARE__QOS_HPP_

namespace coopnav::mw
{

enum class Reliability : int { BestEffort, Reliable };
enum class Durability : int { Volatile, TransientLocal };

/// Vendor-neutral QoS. Every policy here is set explicitly on both writer and reader by
/// both backends, because the vendors' defaults differ (Fast writers transient-local,
/// Cyclone volatile; Fast silently limits a reader to 10 instances).
struct Qos
{
  Reliability reliability{Reliability::Reliable};
  Durability durability{Durability::Volatile};
  int depth{1};                    ///< KEEP_LAST depth, per instance
  double deadline_s{0.0};          ///< 0 = infinite; wall seconds between samples of an instance
  /// 0 = infinite; else MANUAL_BY_TOPIC liveliness with this lease [wall s]: a writer is alive
  /// while it writes at least once per lease. Not AUTOMATIC: Fast DDS asserts automatic
  /// liveliness with a reliable message to every participant of the domain, partitions or
  /// not, every announcement period (about 150 datagrams/s per process at 103 processes).
  double liveliness_lease_s{0.0};
  int max_instances{4096};         ///< keyed instances a reader tracks (one per vehicle/crossroad)
};

/// Named profiles, one per topic role. The why is the point; see docs/ARCHITECTURE.md.
namespace qos
{

/// Periodic vehicle state: the newest sample supersedes older ones, so a lost sample is
/// cheaper to skip than to repair. Best effort, depth 1. The deadline flags a silent
/// vehicle; the liveliness lease (renewed by the samples themselves) detects a killed or
/// stalled process (both work across vendors).
Qos periodic_state();

/// Coordination traffic (orders, ACKs, slots, releases, platoon messages): every sample
/// matters, so reliable. Volatile: a late joiner must not act on old orders.
Qos coordination();

/// Latest-value-wins facts a late joiner needs at once (announced routes, current slot
/// tables, crossroad ownership): reliable + transient-local, depth 1 per instance.
Qos latched();

}  // namespace qos

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__QOS_HPP_
