// The live view's web server: one page (live_view.html, built into the executable) and its data,
// on 127.0.0.1 only (never another interface), from a LiveFeed (live_feed.hpp).
//
//   /             the page
//   /state        {"mode","frames","recorded","done"}
//   /scene        the map, UAVs, tasks and TDMA frame (503 before the run's header)
//   /frame?n=N    frame N's snapshot (404 if not recorded yet)
//   /points?from=I  the curves' points from index I
//   /events?from=N  server-sent events: "frame" events ({"frame":snapshot,"points":[the points
//                 after frame N, then after the last event]}), then "done" when the run is over
//
// The server runs on threads of its own; the frame loop only appends to the feed. A browser that
// reads slowly holds one server thread, never the frame loop: it is sent the newest frame and
// the points it missed when it catches up (nothing queues up for it), and a write that does not
// complete in 5 s drops it.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "agent/common/status.hpp"
#include "channel_emulator/live/live_feed.hpp"

namespace httplib {
class Server;
}

namespace tacc::channel {

inline constexpr const char* kLiveHost = "127.0.0.1";

class LiveServer {
 public:
  // Binds 127.0.0.1:port (0: any free port) and starts serving `feed` (which must outlive the
  // server). Errors: invalid argument "--serve 8080: cannot listen on 127.0.0.1:8080: Address
  // already in use" (a port in use or not permitted).
  static Result<std::unique_ptr<LiveServer>> start(int port, const LiveFeed& feed);
  ~LiveServer();  // stop()
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  int port() const { return port_; }
  std::string url() const;  // http://127.0.0.1:PORT/
  // Ends the event streams and the server's threads. Idempotent.
  void stop();

 private:
  explicit LiveServer(const LiveFeed& feed);
  void routes();

  const LiveFeed& feed_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  int port_ = 0;
};

// The page's HTML (live_view.html), self-contained: inline script and style, no other file.
const std::string& live_view_page();

}  // namespace tacc::channel
