#include "channel_emulator/live/live_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <thread>
#include <httplib.h>

namespace tacc::channel {

namespace {

// How long an event stream waits for a frame before it sends a keep-alive comment.
constexpr std::chrono::milliseconds kEventWait(1000);

// Why 127.0.0.1:port cannot be bound ("Address already in use"), or empty if it can. The server
// binds right after; this only names the reason, which httplib's bind does not report.
std::string bind_problem(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::strerror(errno);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, kLiveHost, &addr.sin_addr);
  std::string problem;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(fd, 1) != 0)
    problem = std::strerror(errno);
  ::close(fd);
  return problem;
}

// The request's parameter `name` as a non-negative integer; 0 if absent or not one.
uint64_t int_param(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return 0;
  const std::string v = req.get_param_value(name);
  uint64_t out = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return ec == std::errc() && end == v.data() + v.size() ? out : 0;
}

}  // namespace

LiveServer::LiveServer(const LiveFeed& feed)
    : feed_(feed), server_(std::make_unique<httplib::Server>()) {}

LiveServer::~LiveServer() { stop(); }

std::string LiveServer::url() const {
  return std::string("http://") + kLiveHost + ":" + std::to_string(port_) + "/";
}

Result<std::unique_ptr<LiveServer>> LiveServer::start(int port, const LiveFeed& feed) {
  std::unique_ptr<LiveServer> s(new LiveServer(feed));
  const std::string where = std::string(kLiveHost) + ":" + std::to_string(port);
  if (port != 0)
    if (const std::string problem = bind_problem(port); !problem.empty())
      return Error::invalid_argument("--serve " + std::to_string(port) + ": cannot listen on " +
                                     where + ": " + problem);
  // Few threads: one per open event stream, and the page's requests.
  s->server_->new_task_queue = [] { return new httplib::ThreadPool(8); };
  s->server_->set_write_timeout(5, 0);
  s->server_->set_keep_alive_max_count(100);
  s->routes();
  const int bound = port == 0 ? s->server_->bind_to_any_port(kLiveHost)
                              : (s->server_->bind_to_port(kLiveHost, port) ? port : -1);
  if (bound <= 0)
    return Error::invalid_argument("--serve " + std::to_string(port) + ": cannot listen on " +
                                   where);
  s->port_ = bound;
  s->thread_ = std::thread([srv = s->server_.get()] { srv->listen_after_bind(); });
  // Running before it is handed out: a stop() earlier than that would be lost.
  while (!s->server_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return s;
}

void LiveServer::stop() {
  if (stopping_.exchange(true)) return;
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

void LiveServer::routes() {
  using httplib::Request;
  using httplib::Response;
  auto json = [](Response& res, const std::string& body) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(body, "application/json");
  };
  server_->Get("/", [](const Request&, Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(live_view_page(), "text/html; charset=utf-8");
  });
  server_->Get("/state", [this, json](const Request&, Response& res) { json(res, feed_.state()); });
  server_->Get("/scene", [this, json](const Request&, Response& res) {
    auto scene = feed_.scene();
    if (!scene) {
      res.status = 503;
      return json(res, "{\"error\":\"no scene yet\"}");
    }
    json(res, *scene);
  });
  server_->Get("/frame", [this, json](const Request& req, Response& res) {
    auto f = feed_.frame(static_cast<int>(std::min<uint64_t>(int_param(req, "n"), 1u << 30)));
    if (!f) {
      res.status = 404;
      return json(res, "{\"error\":\"no such frame\"}");
    }
    json(res, *f);
  });
  server_->Get("/points", [this, json](const Request& req, Response& res) {
    json(res, feed_.points(static_cast<size_t>(int_param(req, "from"))));
  });
  server_->Get("/events", [this](const Request& req, Response& res) {
    res.set_header("Cache-Control", "no-store");
    // ?from=N: the reader has frames 1..N already (their points from /points).
    auto seen = std::make_shared<int>(
        static_cast<int>(std::min<uint64_t>(int_param(req, "from"), 1u << 30)));
    res.set_chunked_content_provider(
        "text/event-stream", [this, seen](size_t, httplib::DataSink& sink) {
          if (stopping_) return false;
          auto u = feed_.next_update(*seen, kEventWait);
          if (!u) {
            if (feed_.done()) {
              const std::string end = "event: done\ndata: {}\n\n";
              sink.write(end.data(), end.size());
              sink.done();
              return true;
            }
            const std::string keep = ": waiting\n\n";
            return sink.write(keep.data(), keep.size());
          }
          *seen = u->frames;
          const std::string event = "event: frame\ndata: " + u->data + "\n\n";
          return sink.write(event.data(), event.size());
        });
  });
}

}  // namespace tacc::channel
