#ifndef COOPNAV__VEHICLE__DISCOVERY_GATE_HPP_
#define COOPNAV__VEHICLE__DISCOVERY_GATE_HPP_

namespace coopnav::vehicle
{

struct DiscoveryGateParams
{
  double min_s{5.0};    ///< never opens sooner (wall seconds after the endpoints were made)
  double quiet_s{2.0};  ///< opens once no new endpoint matched for this long ...
  double max_s{30.0};   ///< ... or at this bound, still matching (the car must go some time)
};

/// \brief When a car whose process came up late (after the fleet's start-up allowance) may
/// depart: once DDS discovery around it has settled, so that it hears the cars near its start
/// and they hear it.
///
/// Why not a fixed wait: endpoint discovery among tens of processes on a loaded host comes in
/// bursts over seconds. With a fixed 5 s a car departed 1.8 m in front of a car whose states it
/// first got 2 s later (run k11d, docs/PERFORMANCE.md). The gate watches the matched endpoint
/// counts (writers of the states the car reads, readers of the state it writes): it opens
/// once neither has grown for `quiet_s`, not before `min_s`, and at `max_s` at the latest.
/// A count that falls (a process ended) is not news of an unheard car, so only growth counts.
class DiscoveryGate
{
public:
  explicit DiscoveryGate(const DiscoveryGateParams & params);

  /// One look at the counts, `elapsed_s` after the endpoints were made. True once open (it
  /// stays open).
  bool update(double elapsed_s, int matched_writers, int matched_readers);
  bool open() const { return open_; }
  /// Opened at max_s with the counts still growing.
  bool timed_out() const { return timed_out_; }
  /// When an endpoint last matched (0 = none since the endpoints were made).
  double last_match_s() const { return last_match_s_; }
  int matched_writers() const { return writers_; }
  int matched_readers() const { return readers_; }

private:
  DiscoveryGateParams params_;
  bool open_{false};
  bool timed_out_{false};
  double last_match_s_{0.0};
  int writers_{0};
  int readers_{0};
};

}  // namespace coopnav::vehicle

#endif  // COOPNAV__VEHICLE__DISCOVERY_GATE_HPP_
