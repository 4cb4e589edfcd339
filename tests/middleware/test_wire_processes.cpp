// Every IDL type between two separate OS processes, for each vendor and across vendors in
// both directions; and the same binary switching vendor by configuration or environment.
#include <gtest/gtest.h>

#include "child_process.hpp"

namespace
{

using coopnav::testing::ChildProcess;
using namespace std::chrono_literals;

struct Pair
{
  const char* sender;
  const char* receiver;
};

// How gtest (and so the CTest listing) prints a pair, instead of its raw bytes.
void PrintTo(const Pair& p, std::ostream* os) { *os << p.sender << " -> " << p.receiver; }

std::vector<std::string> peer_args(const std::string& mode, const std::string& vendor, int domain)
{
  return {WIRE_PEER, mode, "--set", "dds.vendor=" + vendor, "--set", "dds.domain_id=" + std::to_string(domain),
          "--keys", "3", "--timeout", "40"};
}

class WireBetweenProcesses : public ::testing::TestWithParam<Pair>
{
};

TEST_P(WireBetweenProcesses, EveryTypeArrivesIntact)
{
  const int domain = coopnav::testing::unique_domain_id();
  ChildProcess receiver(peer_args("receive", GetParam().receiver, domain));
  ChildProcess sender(peer_args("send", GetParam().sender, domain));
  const auto code = receiver.wait_for(60s);
  sender.stop();
  ASSERT_TRUE(code.has_value()) << "receiver did not finish in 60 s:\n" << receiver.output();
  EXPECT_EQ(*code, 0) << receiver.output() << "\n--- sender ---\n" << sender.output();
  EXPECT_NE(receiver.output().find(std::string("vendor=") + GetParam().receiver), std::string::npos);
  EXPECT_NE(sender.output().find(std::string("vendor=") + GetParam().sender), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, WireBetweenProcesses,
                         ::testing::Values(Pair{"fastdds", "fastdds"}, Pair{"cyclonedds", "cyclonedds"},
                                           Pair{"fastdds", "cyclonedds"}, Pair{"cyclonedds", "fastdds"}),
                         [](const auto& info) {
                           return std::string(info.param.sender) + "_to_" + info.param.receiver;
                         });

/// The vendor a process reports when started with the given environment and arguments.
std::string reported_vendor(const std::vector<std::string>& extra, const std::map<std::string, std::string>& env)
{
  std::vector<std::string> args = {WIRE_PEER, "receive", "--timeout", "0.1", "--set",
                                   "dds.domain_id=" + std::to_string(coopnav::testing::unique_domain_id())};
  args.insert(args.end(), extra.begin(), extra.end());
  ChildProcess p(args, env);
  p.wait_for(30s);
  const std::string out = p.output();
  const auto at = out.find("vendor=");
  return at == std::string::npos ? "(none) " + out : out.substr(at + 7, out.find('\n', at) - at - 7);
}

TEST(VendorSelection, SameBinaryFollowsConfigurationAndEnvironment)
{
  EXPECT_EQ(reported_vendor({"--set", "dds.vendor=fastdds"}, {}), "fastdds");
  EXPECT_EQ(reported_vendor({"--set", "dds.vendor=cyclonedds"}, {}), "cyclonedds");
  EXPECT_EQ(reported_vendor({}, {{"COOPNAV_DDS_VENDOR", "fastdds"}}), "fastdds");
  EXPECT_EQ(reported_vendor({}, {{"COOPNAV_DDS_VENDOR", "cyclonedds"}}), "cyclonedds");
  // mixed: even index -> Fast DDS, odd -> Cyclone DDS.
  EXPECT_EQ(reported_vendor({"--set", "dds.vendor=mixed", "--index", "0"}, {}), "fastdds");
  EXPECT_EQ(reported_vendor({"--set", "dds.vendor=mixed", "--index", "1"}, {}), "cyclonedds");
}

TEST(VendorSelection, UnknownVendorIsAOneLineErrorWithExitCode2)
{
  ChildProcess p({WIRE_PEER, "receive", "--set", "dds.vendor=opendds"});
  const auto code = p.wait_for(10s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  EXPECT_NE(p.output().find("dds.vendor: 'opendds' is not one of fastdds, cyclonedds, mixed"), std::string::npos)
    << p.output();
}

TEST(VendorSelection, UnknownEnvironmentVendorIsRejected)
{
  ChildProcess p({WIRE_PEER, "receive"}, {{"COOPNAV_DDS_VENDOR", "rti"}});
  const auto code = p.wait_for(10s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2) << p.output();
}

}  // namespace
