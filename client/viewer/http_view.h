// The view's HTTP endpoint (cpp-httplib): serves a page on loopback by default. Another bind
// address must be asked for and needs a token, which every request must then carry
// (`?token=...` or `Authorization: Bearer ...`).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "client/viewer/event_hub.h"
#include "common/base/status.h"

namespace httplib {
class Server;
}

namespace virep::viewer {

struct ServeOptions {
  std::string bind{"127.0.0.1"};
  int port{8341};  ///< 0: any free port (see ViewServer::port()).
  std::string token;  ///< Required for a non-loopback bind; at least 16 characters.
};

/// A POST endpoint: the request body in; HTTP status and a JSON reply out. Requests must carry
/// the header `X-Virep: 1` (a cross-site form or script cannot send it without a CORS
/// preflight, which this server never grants).
struct PostRoute {
  std::string path;
  std::function<std::pair<int, std::string>(const std::string& body)> handle;
};

/// A GET endpoint for paths matching `pattern` (a regular expression; its groups are passed).
struct GetRoute {
  struct Reply {
    int status{200};
    std::string type{"text/html; charset=utf-8"};
    std::string body;
  };
  std::string pattern;
  std::function<Reply(const std::vector<std::string>& groups)> handle;
};

/// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopback(const std::string& address);

class ViewServer {
 public:
  /// Binds and starts serving `page` at "/" (unless empty) on its own thread, with `events`
  /// their server-sent stream at "/events" (at most kMaxViewers at a time, 503 beyond), and
  /// the given routes. @returns InvalidArgument for a
  /// non-loopback bind without a token (or a short one), a port outside 0-65535; IoError when
  /// the address cannot be bound.
  static Result<std::unique_ptr<ViewServer>> Start(const ServeOptions& options, std::string page,
                                                   EventHub* events = nullptr, std::vector<PostRoute> posts = {},
                                                   std::vector<GetRoute> gets = {});
  static constexpr int kMaxViewers = 4;
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  /// Event streams open now.
  int viewers() const { return viewers_.load(); }
  /// The address to open (with the token when one is needed).
  std::string url() const;
  /// Replaces the page served at "/" (a station that opened another scene).
  void SetPage(std::string page);
  /// Bodies of POST requests are refused (413) above this size.
  static constexpr size_t kMaxRequestBody = size_t{4} << 20;
  void Stop();

 private:
  ViewServer(ServeOptions options, std::string page, EventHub* events);
  void ServeEvents();
  ServeOptions options_;
  mutable std::mutex page_mu_;
  std::string page_;
  EventHub* events_;
  std::atomic<int> viewers_{0};
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_{0};
};

}  // namespace virep::viewer
