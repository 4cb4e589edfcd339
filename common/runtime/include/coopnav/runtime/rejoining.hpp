// A process's DDS entities that it can make anew, participant included, and when it should.
#pragma once

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "coopnav/middleware/make_participant.hpp"
#include "coopnav/middleware/participant.hpp"

namespace coopnav::runtime
{

/// \brief Tells a main loop that stood still long enough for its peers to have dropped its
/// participant, which then rejoins the domain with a new one (its endpoints made anew).
///
/// Peers drop a participant not announced for 10 s (the lease of both vendors here; announced
/// every 3 s), so a loop that stood 6 s of wall time may have been dropped. Once dropped, a
/// peer may take the participant back after the stall but not its endpoints: measured with a
/// Fast DDS vehicle of a mixed fleet SIGSTOPped for 18 s, some peers never heard it again in
/// 3 runs of 4. A new participant is a stranger to every peer, discovered from scratch.
class StallWatch
{
public:
  static constexpr double kRejoinAfterS = 6.0;

  /// The wall seconds since the last call, if longer than kRejoinAfterS. The first call only
  /// starts the watch: what a process does before its loop (waiting for the fleet's start)
  /// is not a stall.
  std::optional<double> stood_still()
  {
    const auto now = std::chrono::steady_clock::now();
    const auto last = std::exchange(last_, now);
    if (!last) {
      return std::nullopt;
    }
    const double stood = std::chrono::duration<double>(now - *last).count();
    return stood > kRejoinAfterS ? std::optional<double>(stood) : std::nullopt;
  }

private:
  std::optional<std::chrono::steady_clock::time_point> last_;
};

/// \brief Every DDS entity of a process (`Endpoints`, whose member `participant` is the
/// mw::ParticipantPtr the others are made on), which it can delete and make anew on a new
/// participant: rejoining the domain as a stranger (StallWatch says why that is needed).
///
/// The traffic counters of every participant the process has had add up in traffic().
template <class Endpoints>
class Rejoining
{
public:
  using Make = std::function<std::unique_ptr<Endpoints>(mw::ParticipantPtr)>;

  /// `first` is the participant made from `config`; `make` puts the endpoints on one.
  Rejoining(mw::ParticipantConfig config, mw::ParticipantPtr first, Make make)
  : config_(std::move(config)), make_(std::move(make)), ep_(make_(std::move(first)))
  {
  }

  Endpoints & operator*() { return *ep_; }
  Endpoints * operator->() { return ep_.get(); }
  const Endpoints * operator->() const { return ep_.get(); }

  /// Leaves the domain and joins it again with a new participant and new endpoints (logged
  /// with `why`); what the old endpoints held is gone.
  void rejoin(double now_s, const std::string & why)
  {
    mw::add(traffic_before_, ep_->participant->stats());
    ep_.reset();  // the old participant leaves first
    ep_ = make_(mw::make_participant(config_));
    ++rejoins_;
    spdlog::warn("t={:.2f} s: {}: rejoined the DDS domain with a new participant ({} times so far)",
                 now_s, why, rejoins_);
  }

  /// Rejoins if the loop stood still since the last call long enough for the peers to have
  /// dropped this process (StallWatch); if it did, the wall seconds it stood still. Call it
  /// once per loop.
  std::optional<double> rejoin_if_stalled(double now_s)
  {
    const auto stood = stall_watch_.stood_still();
    if (stood) {
      rejoin(now_s, fmt::format("the process stood still {:.1f} s (wall), long enough for its "
                                "peers to have dropped it", *stood));
    }
    return stood;
  }

  int rejoins() const { return rejoins_; }

  /// The traffic of every participant this process has had.
  mw::TrafficStats traffic() const
  {
    mw::TrafficStats all = traffic_before_;
    mw::add(all, ep_->participant->stats());
    return all;
  }

private:
  mw::ParticipantConfig config_;
  Make make_;
  std::unique_ptr<Endpoints> ep_;
  mw::TrafficStats traffic_before_;  // of the participants before the current one
  int rejoins_ = 0;
  StallWatch stall_watch_;
};

}  // namespace coopnav::runtime
