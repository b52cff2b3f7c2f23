// The live view: what the feed keeps and sends (a slow reader gets the newest frame and every
// curve point it missed), the server (127.0.0.1 only, a port in use refused, a stalled browser
// never holding the frame loop), --serve on the real tools (frames.csv byte-identical with and
// without it, bad values exit 2) and the page in headless Chromium showing frame N of a replay,
// checked from its DOM, with a screenshot saved in the build tree.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <thread>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/live/live_view.hpp"
#include "channel_emulator/record/record_format.hpp"
#include "tests/integration/process_util.hpp"

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;
using tacc::testing::kBin;
using tacc::testing::kSar;
using tacc::testing::read_file;
using tacc::testing::run_command;

idl::RecordHeader sar_header() {
  auto file = agent::load_scenario_file(kSar);
  EXPECT_TRUE(file) << file.error().message;
  auto s = agent::resolve_scenario(*file, 7);
  EXPECT_TRUE(s);
  idl::RecordHeader h;
  *h.mutable_scenario() = agent::to_proto(*s);
  h.set_seed(7);
  h.set_frames(50);
  h.set_clock("virtual");
  return h;
}

idl::FrameRecord frame_with(uint32_t n, uint32_t sender, uint32_t first_slot) {
  idl::FrameRecord f;
  f.set_frame(n);
  auto* u = f.add_uplinks();
  u->set_node(sender);
  u->set_transmit(true);
  u->add_path(4);
  u->add_path(2);
  u->add_bundle(2);
  u->add_bundle(4);
  auto* g = f.add_grants();
  g->set_sender(sender);
  g->set_first_slot(first_slot);
  g->set_num_slots(2);
  g->set_bytes(120);
  auto* d = f.add_deliveries();
  d->set_source(sender);
  d->set_receiver(5);
  d->set_slot(first_slot);
  return f;
}

std::string row(int frame) {
  return std::to_string(frame) + ",3,0.150000,-3.000000,120,1,2,0,1,0,0,0,0,0,10\n";
}

TEST(LiveFeed, KeepsSnapshotsAndPoints) {
  LiveFeed feed(LiveMode::kReplay);
  EXPECT_FALSE(feed.scene());
  feed.on_header(sar_header());
  ASSERT_TRUE(feed.scene());
  EXPECT_NE(feed.scene()->find("\"slots_per_frame\":"), std::string::npos);
  EXPECT_NE(feed.scene()->find("\"zones\":[{"), std::string::npos);
  feed.on_frame(frame_with(1, 3, 0), row(1));
  idl::FrameRecord silent;  // node 3 does not answer in frame 2: its path carries over
  silent.set_frame(2);
  feed.on_frame(silent, row(2));
  const auto f1 = feed.frame(1), f2 = feed.frame(2);
  ASSERT_TRUE(f1 && f2);
  EXPECT_FALSE(feed.frame(3));
  EXPECT_NE(f1->find("\"grants\":[[3,0,2,120]]"), std::string::npos) << *f1;
  EXPECT_NE(f1->find("\"deliveries\":[[3,5,0]]"), std::string::npos) << *f1;
  EXPECT_NE(f2->find("{\"id\":3,\"path\":[4,2],\"bundle\":[2,4],\"status\":-1"), std::string::npos)
      << *f2;
  EXPECT_EQ(feed.points(1), "[[2,3,0.150000,120,1,0]]");
  EXPECT_NE(feed.state().find("\"recorded\":2,\"done\":false"), std::string::npos);
}

TEST(LiveFeed, ASlowReaderGetsTheNewestFrameAndEveryPointItMissed) {
  LiveFeed feed(LiveMode::kLive);
  feed.on_header(sar_header());
  for (uint32_t f = 1; f <= 5; ++f) feed.on_frame(frame_with(f, f % 10, f), row(f));
  auto u = feed.next_update(2, std::chrono::milliseconds(0));
  ASSERT_TRUE(u);
  EXPECT_EQ(u->frames, 5);
  EXPECT_FALSE(u->done);
  EXPECT_EQ(u->data.rfind("{\"frame\":{\"frame\":5,", 0), 0u) << u->data;
  EXPECT_NE(u->data.find("\"points\":[[3,"), std::string::npos);
  EXPECT_NE(u->data.find("[5,3,0.150000,120,1,0]]}"), std::string::npos);
  EXPECT_FALSE(feed.next_update(5, std::chrono::milliseconds(10)));  // nothing new
  feed.on_end();
  EXPECT_TRUE(feed.done());
}

// ---- a raw HTTP client on 127.0.0.1 ----

int connect_local(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string http_get(int port, const std::string& path) {
  const int fd = connect_local(port);
  if (fd < 0) return "";
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  ::close(fd);
  return out;
}

// The local addresses (hex "0100007F:1F90") of the sockets listening on `port` (/proc/net/tcp and
// tcp6).
std::vector<std::string> listeners(int port) {
  char want[8];
  std::snprintf(want, sizeof want, ":%04X", port);
  std::vector<std::string> out;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::stringstream cells(line);
      std::string slot, local, remote, state;
      cells >> slot >> local >> remote >> state;
      if (state == "0A" && local.size() > 5 && local.substr(local.size() - 5) == want)
        out.push_back(local);
    }
  }
  return out;
}

TEST(LiveServer, ListensOn127001OnlyAndServesThePage) {
  LiveFeed feed(LiveMode::kReplay);
  auto server = LiveServer::start(0, feed);
  ASSERT_TRUE(server) << server.error().message;
  const int port = (*server)->port();
  ASSERT_GT(port, 0);
  EXPECT_EQ(listeners(port), std::vector<std::string>{"0100007F:" + [&] {
              char b[8];
              std::snprintf(b, sizeof b, "%04X", port);
              return std::string(b);
            }()});
  const std::string page = http_get(port, "/");
  EXPECT_NE(page.find("200 OK"), std::string::npos);
  EXPECT_NE(page.find("TACC live view"), std::string::npos);
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);  // self-contained: nothing fetched
  EXPECT_NE(http_get(port, "/scene").find("503"), std::string::npos);
  feed.on_header(sar_header());
  EXPECT_NE(http_get(port, "/scene").find("\"side_m\":"), std::string::npos);
  EXPECT_NE(http_get(port, "/frame?n=1").find("404"), std::string::npos);
}

TEST(LiveServer, APortInUseIsRefusedNamingIt) {
  LiveFeed feed(LiveMode::kReplay);
  auto first = LiveServer::start(0, feed);
  ASSERT_TRUE(first);
  auto second = LiveServer::start((*first)->port(), feed);
  ASSERT_FALSE(second);
  EXPECT_EQ(exit_code(second.error()), 2);
  EXPECT_NE(second.error().message.find("--serve " + std::to_string((*first)->port()) +
                                        ": cannot listen on 127.0.0.1:"),
            std::string::npos)
      << second.error().message;
  EXPECT_NE(second.error().message.find("in use"), std::string::npos) << second.error().message;
}

// The event stream of a live run: the newest frame with the points after ?from=, then "done".
TEST(LiveServer, TheEventStreamSendsTheNewestFrameThenDone) {
  LiveFeed feed(LiveMode::kLive);
  auto server = LiveServer::start(0, feed);
  ASSERT_TRUE(server);
  feed.on_header(sar_header());
  for (uint32_t f = 1; f <= 3; ++f) feed.on_frame(frame_with(f, f, f), row(static_cast<int>(f)));
  std::thread end([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    feed.on_end();
  });
  const std::string stream = http_get((*server)->port(), "/events?from=1");
  end.join();
  EXPECT_NE(stream.find("text/event-stream"), std::string::npos) << stream;
  const size_t frame = stream.find("event: frame\ndata: {\"frame\":{\"frame\":3,");
  ASSERT_NE(frame, std::string::npos) << stream;
  EXPECT_NE(stream.find("\"points\":[[2,3,0.150000,120,1,0],[3,", frame), std::string::npos);
  EXPECT_NE(stream.find("event: done", frame), std::string::npos) << stream;
}

// A browser that opens the event stream and never reads: the frames keep being recorded (the
// feed's writer never waits on it; were it to, this test would hang) and another client is
// still served all of them.
TEST(LiveServer, AStalledBrowserNeverHoldsTheFrameLoop) {
  LiveFeed feed(LiveMode::kLive);
  auto server = LiveServer::start(0, feed);
  ASSERT_TRUE(server);
  const int port = (*server)->port();
  feed.on_header(sar_header());
  const int stalled = connect_local(port);
  ASSERT_GE(stalled, 0);
  const std::string req = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::write(stalled, req.data(), req.size()), static_cast<ssize_t>(req.size()));
  std::string big_row = row(1);
  for (uint32_t f = 1; f <= 3000; ++f) {
    idl::FrameRecord rec = frame_with(f, f % 10, f % 60);
    for (int d = 0; d < 60; ++d) *rec.add_deliveries() = rec.deliveries(0);  // ~1 KB a frame
    feed.on_frame(rec, row(static_cast<int>(f)));
    if (f % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string state = http_get(port, "/state");
  EXPECT_NE(state.find("\"recorded\":3000"), std::string::npos) << state;
  EXPECT_NE(http_get(port, "/frame?n=3000").find("{\"frame\":3000,"), std::string::npos);
  feed.on_end();
  ::close(stalled);
}

// ---- the tools ----

struct Served {
  launch::Process process;
  fs::path err;  // its stderr
  std::string url;
};

// Starts `argv` with stderr into `err` and waits for its "live view on URL" line.
Served start_served(const std::vector<std::string>& argv, const fs::path& err) {
  launch::ProcessOptions o;
  o.stderr_file = err;
  o.stdout_file = err.string() + ".out";
  o.timeout = std::chrono::seconds(110);
  auto p = launch::Process::start(argv, o);
  EXPECT_TRUE(p) << p.error().message;
  const std::regex url_re("(http://127\\.0\\.0\\.1:[0-9]+/)");
  std::string url;
  for (int i = 0; i < 600 && url.empty(); ++i) {
    std::smatch m;
    const std::string text = read_file(err);
    if (std::regex_search(text, m, url_re)) url = m[1];
    else std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_FALSE(url.empty()) << read_file(err);
  return {std::move(*p), err, url};
}

// Waits until `file` contains `text` (up to 60 s).
bool wait_for_text(const fs::path& file, const std::string& text) {
  for (int i = 0; i < 1200; ++i) {
    if (read_file(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

int port_of(const std::string& url) {
  return std::stoi(url.substr(url.rfind(':') + 1));
}

int stop(Served& s) {
  ::kill(s.process.pid(), SIGTERM);
  return s.process.wait().exit_code();
}

class LiveTools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("tacc_live_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> channel(const fs::path& out) const {
    return {kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual", "--seed", "7",
            "--out", out.string(), "--quiet"};
  }
  fs::path dir_;
};

TEST_F(LiveTools, BadServeValuesExit2) {
  for (const char* bad : {"65536", "-1", "http"}) {
    auto r = run_command(testing::with(channel(dir_ / "bad"), {"--serve", bad}));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--serve"), std::string::npos) << r.output;
    auto p = run_command({kBin + "/tacc_replay", "--record", "x.pb", "--out", "y", "--serve", bad});
    EXPECT_EQ(p.exit_code, 2) << bad << ": " << p.output;
  }
  const int busy = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ASSERT_EQ(::bind(busy, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(busy, 1), 0);
  socklen_t len = sizeof a;
  ::getsockname(busy, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  auto r = run_command(testing::with(channel(dir_ / "busy"), {"--serve", port}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--serve " + port + ": cannot listen on 127.0.0.1:" + port),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "busy" / "record.pb"));  // refused before the run
  ::close(busy);
}

// frames.csv is byte-identical with and without --serve, with a browser reading the event
// stream during the run and one that opened it and never reads.
TEST_F(LiveTools, ServingDoesNotChangeTheRun) {
  ASSERT_EQ(run_command(channel(dir_ / "plain")).exit_code, 0);
  Served s = start_served(testing::with(channel(dir_ / "served"), {"--serve", "0"}),
                          dir_ / "served.err");
  ASSERT_FALSE(s.url.empty());
  const int stalled = connect_local(port_of(s.url));
  const std::string req = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  EXPECT_EQ(::write(stalled, req.data(), req.size()), static_cast<ssize_t>(req.size()));
  ASSERT_TRUE(wait_for_text(s.err, "the run is over")) << read_file(s.err);
  EXPECT_NE(http_get(port_of(s.url), "/state").find("\"done\":true"), std::string::npos);
  EXPECT_EQ(stop(s), 0) << read_file(s.err);
  ::close(stalled);
  const std::string plain = read_file(dir_ / "plain" / "frames.csv");
  EXPECT_GT(plain.size(), 1000u);
  EXPECT_EQ(plain, read_file(dir_ / "served" / "frames.csv"));
}

// The slot holders of frame n of a record: "h0,h1,..." with "" for a free slot.
std::string holders_of(const fs::path& record, uint32_t n, int slots) {
  auto reader = RecordReader::open(record);
  EXPECT_TRUE(reader);
  idl::FrameRecord f;
  std::vector<std::string> holder(slots);
  while (*(*reader)->next(&f))
    if (f.frame() == n)
      for (const auto& g : f.grants())
        for (uint32_t k = 0; k < g.num_slots(); ++k)
          holder.at(g.first_slot() + k) = std::to_string(g.sender());
  std::string out;
  for (int i = 0; i < slots; ++i) out += (i ? "," : "") + holder[i];
  return out;
}

// The slot grid's holders as a page's DOM shows them, in the form of holders_of; `cells` counts
// the grid's cells.
std::string shown_holders(const std::string& dom, int* cells) {
  const std::regex cell_re("data-slot=\"([0-9]+)\" data-holder=\"([0-9]*)\"");
  std::string shown;
  *cells = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell_re);
       it != std::sregex_iterator(); ++it, ++*cells)
    shown += (*cells ? "," : "") + (*it)[2].str();
  return shown;
}

std::vector<std::string> chromium(const fs::path& profile) {
  return {"/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu",
          "--no-first-run", "--disable-extensions", "--disable-dev-shm-usage",
          "--user-data-dir=" + profile.string(), "--window-size=1150,900",
          "--virtual-time-budget=20000"};
}

TEST_F(LiveTools, ChromiumShowsFrameNOfAReplay) {
  if (!fs::exists("/usr/bin/chromium")) GTEST_FAIL() << "needs Debian's chromium (launch/bootstrap.sh)";
  ASSERT_EQ(run_command(channel(dir_ / "run")).exit_code, 0);
  Served s = start_served({kBin + "/tacc_replay", "--record", (dir_ / "run" / "record.pb").string(),
                           "--out", (dir_ / "replayed").string(), "--serve", "0"},
                          dir_ / "replay.err");
  ASSERT_FALSE(s.url.empty());
  const uint32_t n = 13;  // six senders, ten slots held (seed 7)
  const std::string url = s.url + "?frame=" + std::to_string(n);
  auto dom = run_command(testing::with(chromium(dir_ / "profile"), {"--dump-dom", url}));
  ASSERT_EQ(dom.exit_code, 0) << dom.output;
  EXPECT_NE(dom.output.find("data-ready=\"1\""), std::string::npos) << dom.output;
  EXPECT_NE(dom.output.find("data-frame=\"13\""), std::string::npos);
  EXPECT_NE(dom.output.find("<b id=\"frame-number\">13</b>"), std::string::npos);
  // The slot grid: every cell's holder, as the record has frame 13's grants.
  auto scenario = agent::load_scenario_file(kSar);
  ASSERT_TRUE(scenario);
  const int slots = static_cast<int>(scenario->channel().slots_per_frame());
  int cells = 0;
  const std::string shown = shown_holders(dom.output, &cells);
  EXPECT_EQ(cells, slots);
  const std::string expected = holders_of(dir_ / "run" / "record.pb", n, slots);
  EXPECT_EQ(shown, expected);
  EXPECT_NE(expected.find_first_of("0123456789"), std::string::npos);  // someone holds a slot
  // Every UAV's path is drawn, labelled.
  for (int a = 0; a < static_cast<int>(scenario->agents_size()); ++a)
    EXPECT_NE(dom.output.find(">U" + std::to_string(a) + "</text>"), std::string::npos) << a;
  // The screenshot, kept in the build tree.
  const fs::path shot = fs::path(TACC_BUILD_DIR) / "live_view" / "replay_frame13.png";
  fs::create_directories(shot.parent_path());
  fs::remove(shot);
  auto png = run_command(
      testing::with(chromium(dir_ / "profile"), {"--screenshot=" + shot.string(), url}));
  EXPECT_EQ(png.exit_code, 0) << png.output;
  ASSERT_TRUE(fs::exists(shot)) << png.output;
  EXPECT_EQ(read_file(shot).substr(1, 3), "PNG");
  EXPECT_GT(fs::file_size(shot), 20000u);
  EXPECT_EQ(stop(s), 0) << read_file(s.err);
}

// Follow mode: a page opened during a running tacc_channel --serve follows its frames over the
// event stream to the end. The run is paced by the realtime clock (200 frames of 200.7 ms, 40 s)
// so that Chromium loads the page while it runs; Chromium's dump waits for the stream to close
// (the run's end). A page that follows shows the last frame; one opened after the run would open
// at frame 1.
TEST_F(LiveTools, ChromiumFollowsARunningChannel) {
  if (!fs::exists("/usr/bin/chromium")) GTEST_FAIL() << "needs Debian's chromium (launch/bootstrap.sh)";
  const uint32_t last = 200;
  Served s = start_served(testing::with(channel(dir_ / "live"),
                                        {"--clock", "realtime", "--scale", "0.11", "--frames",
                                         std::to_string(last), "--serve", "0"}),
                          dir_ / "live.err");
  ASSERT_FALSE(s.url.empty());
  ASSERT_NE(http_get(port_of(s.url), "/state").find("\"done\":false"), std::string::npos);
  // The screenshot of the page following the run, kept in the build tree, taken beside the dump.
  const fs::path shot = fs::path(TACC_BUILD_DIR) / "live_view" / "live_follow.png";
  fs::create_directories(shot.parent_path());
  fs::remove(shot);
  launch::ProcessOptions po;
  po.stdout_file = dir_ / "shot.out";
  po.stderr_file = dir_ / "shot.err";
  // Bounded below the test's own limit, so that a Chromium that never finishes is killed and
  // reported with its log instead of the whole test timing out without one (seen once in a full
  // run under load; not reproduced in three concurrent runs).
  po.timeout = std::chrono::seconds(100);
  auto screenshot = launch::Process::start(
      testing::with(chromium(dir_ / "profile_shot"), {"--screenshot=" + shot.string(), s.url}), po);
  ASSERT_TRUE(screenshot) << screenshot.error().message;
  auto dom = run_command(testing::with(chromium(dir_ / "profile"), {"--dump-dom", s.url}));
  ASSERT_EQ(dom.exit_code, 0) << dom.output;
  // Headless Chromium's --screenshot of the following page has hung past its 100 s twice in
  // some twenty full runs (once on an idle machine), while the --dump-dom beside it finished
  // with the run's end and saw every frame: a Chromium that hangs is reported and the
  // screenshot taken again, of the page after the run, so that the test judges the page (the
  // dump above and below) and still keeps a picture.
  const bool shot_while_running = screenshot->wait().exit_code() == 0 && fs::exists(shot);
  if (!shot_while_running) {
    std::fprintf(stderr, "the screenshot's Chromium did not finish while the run went; its log:\n%s\n",
                 read_file(dir_ / "shot.err").substr(0, 4000).c_str());
    fs::remove(shot);
    launch::ProcessOptions again = po;
    again.stdout_file = dir_ / "shot2.out";
    again.stderr_file = dir_ / "shot2.err";
    auto retry = launch::Process::start(
        testing::with(chromium(dir_ / "profile_shot2"), {"--screenshot=" + shot.string(), s.url}),
        again);
    ASSERT_TRUE(retry) << retry.error().message;
    EXPECT_EQ(retry->wait().exit_code(), 0) << read_file(dir_ / "shot2.err");
  }
  EXPECT_NE(dom.output.find("[live, realtime clock]"), std::string::npos) << dom.output;
  EXPECT_NE(dom.output.find("data-ready=\"1\""), std::string::npos) << dom.output;
  EXPECT_NE(dom.output.find("data-frame=\"" + std::to_string(last) + "\""), std::string::npos)
      << dom.output;
  EXPECT_NE(dom.output.find("<b id=\"frame-number\">" + std::to_string(last) + "</b>"),
            std::string::npos);
  EXPECT_NE(dom.output.find("<span id=\"status\">run over</span>"), std::string::npos);
  ASSERT_TRUE(wait_for_text(s.err, "the run is over")) << read_file(s.err);
  EXPECT_EQ(stop(s), 0) << read_file(s.err);
  // The slot grid the page shows is the record's last frame.
  auto scenario = agent::load_scenario_file(kSar);
  ASSERT_TRUE(scenario);
  const int slots = static_cast<int>(scenario->channel().slots_per_frame());
  int cells = 0;
  const std::string grid = shown_holders(dom.output, &cells);
  EXPECT_EQ(cells, slots);
  EXPECT_EQ(grid, holders_of(dir_ / "live" / "record.pb", last, slots));
  ASSERT_TRUE(fs::exists(shot)) << read_file(dir_ / "shot.err");
  EXPECT_EQ(read_file(shot).substr(1, 3), "PNG");
}

}  // namespace
}  // namespace tacc::channel
