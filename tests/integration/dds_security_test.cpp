// DDS Security (agent/dds/security.hpp), on loopback, each test with a CA of its own in a
// temporary directory: a participant without a certificate of the run's CA matches nothing; node
// 3's identity cannot publish as node 5, and what it claims for node 5 in its own partition is
// refused; the episode control and the policy weights of anyone but the channel never reach an
// agent; a secured episode is the unsecured one, frame for frame.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/security.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"
#include "idl/run_summary.pb.h"
#include "launch/process/processes.hpp"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using tacc::agent::DdsConfig;
using tacc::agent::DdsParticipant;
using tacc::testing::kBin;
using tacc::testing::kSar;
using tacc::testing::read_file;
using tacc::testing::run_command;

// A temporary directory, removed with everything in it.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
    fs::permissions(path, fs::perms::owner_all);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

class DdsSecurity : public ::testing::Test {
 protected:
  static constexpr int kNodes = 10;
  void SetUp() override {
    ASSERT_TRUE(held_.acquire(-1));  // a domain no run uses meanwhile (tacc_launch's lock)
    auto st = tacc::agent::make_security_directory(run_.path, held_.domain(), kNodes);
    ASSERT_TRUE(st) << st.message();
  }
  // A participant of the run (server: the channel's role in the discovery star).
  std::unique_ptr<DdsParticipant> participant(const std::string& identity,
                                              const fs::path& security_dir, bool server = false) {
    DdsConfig c;
    c.domain = held_.domain();
    c.discovery =
        server ? tacc::agent::DiscoveryRole::kServer : tacc::agent::DiscoveryRole::kClient;
    c.security_dir = security_dir.string();
    c.identity = identity;
    auto p = DdsParticipant::create(c, "tacc_test_" + identity);
    EXPECT_TRUE(p) << p.error().message;
    return p ? std::move(*p) : nullptr;
  }
  template <typename PubSub>
  Topic* topic(DdsParticipant& p, const std::string& name) {
    auto t = p.topic(name, TypeSupport(new PubSub()));
    EXPECT_TRUE(t) << t.error().message;
    return t ? *t : nullptr;
  }
  tacc::launch::DomainLock held_;
  TempDir run_{"tacc_security_run"};
};

template <typename Entity, typename Status, typename Get>
bool wait_matched(Entity* e, Get get, int count) {
  Status s;
  for (int i = 0; i < 3000; ++i) {  // 30 s on a loaded machine; only a failure waits that long
    (e->*get)(s);
    if (s.current_count >= count) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}
bool writer_matched(DataWriter* w, int count = 1) {
  return wait_matched<DataWriter, PublicationMatchedStatus>(
      w, &DataWriter::get_publication_matched_status, count);
}
bool reader_matched(DataReader* r, int count = 1) {
  return wait_matched<DataReader, SubscriptionMatchedStatus>(
      r, &DataReader::get_subscription_matched_status, count);
}
int writer_matches(DataWriter* w) {
  PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}
int reader_matches(DataReader* r) {
  SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

// The permissions are the contract's topic table: node 3 publishes its shared topics in its own
// partition and reads its own downlink only; the channel writes every downlink.
TEST_F(DdsSecurity, PermissionsComeFromTheContract) {
  const std::string node3 = read_file(run_.path / "permissions_node_3.xml");
  const std::string channel = read_file(run_.path / "permissions_channel.xml");
  EXPECT_NE(node3.find("<partition>" + tacc::agent::node_partition(3) + "</partition>"),
            std::string::npos);
  EXPECT_EQ(node3.find(tacc::agent::node_partition(5)), std::string::npos);
  EXPECT_NE(node3.find("<topic>" + tacc::agent::downlink_topic(3) + "</topic>"), std::string::npos);
  EXPECT_EQ(node3.find(tacc::agent::downlink_topic(5)), std::string::npos);
  for (int j = 0; j < kNodes; ++j)
    EXPECT_NE(channel.find("<topic>" + tacc::agent::downlink_topic(j) + "</topic>"),
              std::string::npos);
  EXPECT_NE(node3.find(tacc::agent::identity_subject("node_3")), std::string::npos);
  // Signed, and the CA's key is gone.
  for (const char* f : {"governance.p7s", "permissions_node_3.p7s", "permissions_channel.p7s",
                        "ca.cert.pem", "node_3.cert.pem", "node_3.key.pem", "channel.key.pem"})
    EXPECT_TRUE(fs::is_regular_file(run_.path / f)) << f;
  EXPECT_FALSE(fs::exists(run_.path / "ca.key.pem"));
  EXPECT_EQ(fs::status(run_.path / "node_3.key.pem").permissions() & fs::perms::group_read,
            fs::perms::none);
}

// A participant without certificate, and one with a certificate of another run's CA (that run's
// node 1, with its permissions), match no endpoint of the run: neither the channel's writers nor
// its readers.
TEST_F(DdsSecurity, ParticipantWithoutTheRunsCertificateMatchesNoTopic) {
  TempDir other("tacc_security_other");
  ASSERT_TRUE(tacc::agent::make_security_directory(other.path, held_.domain(), kNodes));
  auto channel = participant("channel", run_.path, true);
  ASSERT_TRUE(channel);
  Topic* ctl_t = topic<tacc::dds::EpisodeControlPubSubType>(*channel, tacc::agent::kControlTopic);
  Topic* up_t = topic<tacc::dds::UplinkPubSubType>(*channel, tacc::agent::kUplinkTopic);
  Topic* down_t = topic<tacc::dds::DownlinkPubSubType>(*channel, tacc::agent::downlink_topic(1));
  auto ctl_w = channel->writer(ctl_t, tacc::agent::kStateWriterProfile);
  auto down_w = channel->writer(down_t, tacc::agent::kFrameWriterProfile);
  auto up_r =
      channel->reader(up_t, tacc::agent::kFrameReaderProfile, tacc::agent::node_partitions());
  ASSERT_TRUE(ctl_w && down_w && up_r);

  // Intruders first, then a genuine node: once the genuine node is matched the intruders, which
  // need no handshake or fail theirs, have been through discovery too.
  std::vector<std::unique_ptr<DdsParticipant>> intruders;
  intruders.push_back(participant("node_1", ""));          // no security at all
  intruders.push_back(participant("node_1", other.path));  // another run's CA
  std::vector<DataReader*> spies;
  std::vector<DataWriter*> forgers;
  for (auto& p : intruders) {
    ASSERT_TRUE(p);
    spies.push_back(
        *p->reader(topic<tacc::dds::EpisodeControlPubSubType>(*p, tacc::agent::kControlTopic),
                   tacc::agent::kStateReaderProfile));
    spies.push_back(
        *p->reader(topic<tacc::dds::DownlinkPubSubType>(*p, tacc::agent::downlink_topic(1)),
                   tacc::agent::kFrameReaderProfile));
    forgers.push_back(*p->writer(topic<tacc::dds::UplinkPubSubType>(*p, tacc::agent::kUplinkTopic),
                                 tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(1)));
  }
  auto node = participant("node_1", run_.path);
  ASSERT_TRUE(node);
  auto node_ctl =
      node->reader(topic<tacc::dds::EpisodeControlPubSubType>(*node, tacc::agent::kControlTopic),
                   tacc::agent::kStateReaderProfile);
  auto node_up = node->writer(topic<tacc::dds::UplinkPubSubType>(*node, tacc::agent::kUplinkTopic),
                              tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(1));
  ASSERT_TRUE(node_ctl && node_up);
  ASSERT_TRUE(reader_matched(*node_ctl));
  ASSERT_TRUE(reader_matched(*up_r));
  ASSERT_TRUE(writer_matched(*node_up));

  tacc::dds::EpisodeControl start;
  start.run_id(7);
  start.command(tacc::agent::kCommandStart);
  ASSERT_TRUE((*ctl_w)->write(&start));
  tacc::dds::Uplink forged;
  forged.node(1);
  for (DataWriter* w : forgers) ASSERT_TRUE(w->write(&forged));
  tacc::dds::Uplink genuine;
  genuine.node(1);
  genuine.frame(42);
  ASSERT_TRUE((*node_up)->write(&genuine));
  // The genuine node gets the start; the channel gets the genuine uplink and nothing else.
  ASSERT_TRUE((*node_ctl)->wait_for_unread_message(eprosima::fastrtps::Duration_t(30, 0)));
  ASSERT_TRUE((*up_r)->wait_for_unread_message(eprosima::fastrtps::Duration_t(30, 0)));
  ASSERT_EQ((*ctl_w)->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)),
            ReturnCode_t::RETCODE_OK);
  for (DataWriter* w : forgers) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  std::vector<uint32_t> frames;
  tacc::dds::Uplink u;
  SampleInfo info;
  while ((*up_r)->take_next_sample(&u, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) frames.push_back(u.frame());
  EXPECT_EQ(frames, std::vector<uint32_t>{42});
  EXPECT_EQ(reader_matches(*up_r), 1);  // the genuine node only
  EXPECT_EQ(writer_matches(*ctl_w), 1);
  EXPECT_EQ(writer_matches(*down_w), 0);
  for (DataReader* r : spies) {
    EXPECT_EQ(reader_matches(r), 0);
    tacc::dds::EpisodeControl c;
    EXPECT_NE(r->take_next_sample(&c, &info), ReturnCode_t::RETCODE_OK);
  }
  for (DataWriter* w : forgers) EXPECT_EQ(writer_matches(w), 0);
}

// Node 3's certificate and permissions: it cannot create a writer in node 5's partition, nor on
// the channel's topics; what it publishes in its own partition claiming node 5 is known to come
// from node 3's partition (DdsParticipant::from_node, what the channel and the trainer check).
// The policy weights reach a node from the channel only.
TEST_F(DdsSecurity, NodeThreeCannotWriteAsNodeFiveNorAsTheChannel) {
  auto channel = participant("channel", run_.path, true);
  ASSERT_TRUE(channel);
  auto up_r =
      channel->reader(topic<tacc::dds::UplinkPubSubType>(*channel, tacc::agent::kUplinkTopic),
                      tacc::agent::kFrameReaderProfile, tacc::agent::node_partitions());
  auto weights_w = channel->writer(
      topic<tacc::dds::PolicyWeightsPubSubType>(*channel, tacc::agent::kPolicyWeightsTopic),
      tacc::agent::kWeightsWriterProfile);
  ASSERT_TRUE(up_r && weights_w);

  auto node3 = participant("node_3", run_.path);
  ASSERT_TRUE(node3);
  Topic* up_t = topic<tacc::dds::UplinkPubSubType>(*node3, tacc::agent::kUplinkTopic);
  Topic* down5_t = topic<tacc::dds::DownlinkPubSubType>(*node3, tacc::agent::downlink_topic(5));
  ASSERT_TRUE(up_t && down5_t);
  EXPECT_FALSE(
      node3->writer(up_t, tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(5)));
  EXPECT_FALSE(node3->writer(up_t, tacc::agent::kFrameWriterProfile));  // the default partition
  EXPECT_FALSE(
      node3->writer(topic<tacc::dds::EpisodeControlPubSubType>(*node3, tacc::agent::kControlTopic),
                    tacc::agent::kStateWriterProfile));
  EXPECT_FALSE(node3->writer(
      topic<tacc::dds::PolicyWeightsPubSubType>(*node3, tacc::agent::kPolicyWeightsTopic),
      tacc::agent::kWeightsWriterProfile));
  EXPECT_FALSE(node3->writer(down5_t, tacc::agent::kFrameWriterProfile));
  EXPECT_FALSE(node3->reader(down5_t, tacc::agent::kFrameReaderProfile));  // nor read node 5's
  auto own = node3->writer(up_t, tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(3));
  ASSERT_TRUE(own) << own.error().message;

  auto node5 = participant("node_5", run_.path);
  ASSERT_TRUE(node5);
  auto weights_r = node5->reader(
      topic<tacc::dds::PolicyWeightsPubSubType>(*node5, tacc::agent::kPolicyWeightsTopic),
      tacc::agent::kWeightsReaderProfile);
  ASSERT_TRUE(weights_r);
  ASSERT_TRUE(writer_matched(*own));
  ASSERT_TRUE(writer_matched(*weights_w));

  tacc::dds::Uplink claim;
  claim.node(5);
  ASSERT_TRUE((*own)->write(&claim));
  ASSERT_TRUE((*up_r)->wait_for_unread_message(eprosima::fastrtps::Duration_t(30, 0)));
  tacc::dds::Uplink u;
  SampleInfo info;
  ASSERT_EQ((*up_r)->take_next_sample(&u, &info), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(u.node(), 5);
  EXPECT_FALSE(channel->from_node(info.publication_handle, 5));
  EXPECT_TRUE(channel->from_node(info.publication_handle, 3));

  tacc::dds::PolicyWeights w;
  w.version(3);
  ASSERT_TRUE((*weights_w)->write(&w));
  ASSERT_TRUE((*weights_r)->wait_for_unread_message(eprosima::fastrtps::Duration_t(30, 0)));
  ASSERT_EQ((*weights_r)->take_next_sample(&w, &info), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(w.version(), 3u);
  EXPECT_EQ(reader_matches(*weights_r), 1);  // the channel's writer, no other
}

std::string frames_of(const fs::path& run) { return read_file(run / "frames.csv"); }

// Real processes: a secured run of 6 agent processes (the rest virtual) while intruders, one
// without certificate and one with node 3's, forge a stop of the episode, policy weights and
// uplinks for node 5. The agents never see the forged stop (none is lost, none misses an uplink),
// the channel refuses node 3's claims for node 5, and the episode is the unsecured one, which is
// the all-virtual one.
TEST_F(DdsSecurity, ForgeriesNeverReachTheSwarmAndTheEpisodeIsUnchanged) {
  TempDir out("tacc_security_episode");
  const uint64_t run_id = 5151;
  std::atomic<bool> done{false};
  std::atomic<int> forged{0};
  auto plain = participant("node_3", "");
  auto node3 = participant("node_3", run_.path);
  ASSERT_TRUE(plain && node3);
  Topic* plain_ctl = topic<tacc::dds::EpisodeControlPubSubType>(*plain, tacc::agent::kControlTopic);
  Topic* plain_w =
      topic<tacc::dds::PolicyWeightsPubSubType>(*plain, tacc::agent::kPolicyWeightsTopic);
  auto stop_w = plain->writer(plain_ctl, tacc::agent::kStateWriterProfile);
  auto weights_w = plain->writer(plain_w, tacc::agent::kWeightsWriterProfile);
  auto claim_w =
      node3->writer(topic<tacc::dds::UplinkPubSubType>(*node3, tacc::agent::kUplinkTopic),
                    tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(3));
  ASSERT_TRUE(stop_w && weights_w && claim_w);
  std::thread intruder([&] {
    tacc::dds::EpisodeControl stop;
    stop.run_id(run_id);
    stop.command(tacc::agent::kCommandShutdown);
    tacc::dds::PolicyWeights w;
    w.run_id(run_id);
    w.version(1000);
    tacc::dds::Uplink claim;
    claim.run_id(run_id);
    claim.node(5);
    for (uint32_t f = 1; !done; ++f) {
      for (uint32_t e = 0; e < 2; ++e) {
        stop.episode(e);
        (*stop_w)->write(&stop);
      }
      (*weights_w)->write(&w);
      claim.frame(f % 800);
      (*claim_w)->write(&claim);
      ++forged;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const std::string domain = std::to_string(held_.domain());
  tacc::testing::ProcessRun channel{};
  std::thread tc([&] {
    channel = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "mixed:6",
                           "--frames", "400", "--barrier-timeout-ms", "20000", "--quiet",
                           "--domain", domain, "--run-id", std::to_string(run_id), "--security",
                           run_.path.string(), "--out", (out.path / "secured").string()});
  });
  std::vector<std::thread> agents;
  std::vector<tacc::testing::ProcessRun> agent_runs(6);
  for (int a = 0; a < 6; ++a)
    agents.emplace_back([&, a] {
      agent_runs[a] = run_command({kBin + "/tacc_agent", "--node", std::to_string(a), "--scenario",
                                   kSar, "--domain", domain, "--run-id", std::to_string(run_id),
                                   "--security", run_.path.string()});
    });
  tc.join();
  for (auto& t : agents) t.join();
  done = true;
  intruder.join();
  ASSERT_EQ(channel.exit_code, 0) << channel.output;
  for (const auto& r : agent_runs) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("version 1000"), std::string::npos) << r.output;
  }
  EXPECT_GT(forged.load(), 20);
  // Refused for the writer's partition before node 5 answered, for being another writer after.
  EXPECT_TRUE(channel.output.find("claiming node 5: its writer is not in the node's partition") !=
                  std::string::npos ||
              channel.output.find("claiming node 5: sent by another DDS writer") !=
                  std::string::npos)
      << channel.output;
  const tacc::idl::RunSummary s = tacc::testing::summary_of(out.path / "secured");
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_EQ(s.channel().missing_uplinks(), 0);
  EXPECT_GT(s.channel().invalid_uplinks(), 0);

  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--frames", "400", "--quiet", "--out", (out.path / "virtual").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  // The forged claims count as invalid uplinks: compare without that column (found by name in
  // the header line).
  auto without_invalid = [](const std::string& csv) {
    std::stringstream in(csv), o;
    int skip = -1;
    for (std::string line; std::getline(in, line);) {
      std::stringstream cells(line);
      std::string cell;
      for (int col = 0; std::getline(cells, cell, ','); ++col) {
        if (skip < 0 && cell == "invalid_uplinks") skip = col;
        if (col != skip) o << cell << ',';
      }
      o << '\n';
    }
    EXPECT_GE(skip, 0) << "no invalid_uplinks column";
    return o.str();
  };
  EXPECT_EQ(without_invalid(frames_of(out.path / "secured")),
            without_invalid(frames_of(out.path / "virtual")));
}

// tacc_launch --security on: every process a tacc_agent, the CA made for the run in a temporary
// directory and removed afterwards; frames.csv is the unsecured run's, byte for byte.
TEST(DdsSecurityLaunch, SecuredEpisodeEqualsTheUnsecuredOne) {
  TempDir out("tacc_security_launch");
  auto launch = [&](const std::string& security) {
    return run_command({kBin + "/tacc_launch", "--scenario", kSar, "--out",
                        (out.path / security).string(), "--seed", "11", "--frames", "300",
                        "--security", security, "--quiet"});
  };
  auto off = launch("off");
  ASSERT_EQ(off.exit_code, 0) << off.output;
  auto on = launch("on");
  ASSERT_EQ(on.exit_code, 0) << on.output;
  EXPECT_EQ(frames_of(out.path / "on"), frames_of(out.path / "off"));
  // The run's domain and id are in no child's command line (ps), the provenance shows it.
  const std::string summary = read_file(out.path / "on" / "summary.json");
  EXPECT_EQ(summary.find("--run-id"), std::string::npos);
  EXPECT_EQ(summary.find("--domain"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(out.path / "on" / "logs" / "security.log"));
}

}  // namespace

namespace {

// tacc_trainer --mode dds --security on: the learner holds the channel's identity, the agents
// their nodes'; every decision arrives (no gap, nothing missing, nothing refused).
TEST(DdsSecurityLaunch, TrainerOverSecuredDdsLosesNoExperience) {
  TempDir out("tacc_security_trainer");
  auto r = run_command({kBin + "/tacc_trainer", "--mode", "dds", "--security", "on", "--scenario",
                        kSar, "--iterations", "2", "--episodes-per-iteration", "2", "--seed", "5",
                        "--out", (out.path / "train").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 gaps, 0 missing, 0 repeats, 0 invalid"), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(out.path / "train" / "policy.pb"));
}

}  // namespace
