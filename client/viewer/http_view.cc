#include "client/viewer/http_view.h"

#include <httplib.h>

#include <memory>
#include <utility>

namespace virep::viewer {

namespace {

constexpr size_t kMinTokenLength = 16;

// Compares without leaking the length of the matching prefix through timing.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

bool Authorized(const httplib::Request& req, const std::string& token) {
  if (token.empty()) return true;
  if (req.has_param("token") && SameToken(req.get_param_value("token"), token)) return true;
  const std::string auth = req.get_header_value("Authorization");
  return auth.rfind("Bearer ", 0) == 0 && SameToken(auth.substr(7), token);
}

}  // namespace

bool IsLoopback(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

ViewServer::ViewServer(ServeOptions options, std::string page, EventHub* events)
    : options_(std::move(options)), page_(std::move(page)), events_(events), http_(std::make_unique<httplib::Server>()) {}

// Server-sent events: the changed events every time there are some, a ping every second
// otherwise (the page sees a live link; a dead viewer is noticed by the failing write),
// reconnect after 1 s.
void ViewServer::ServeEvents() {
  http_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (viewers_.fetch_add(1) >= kMaxViewers) {
      viewers_.fetch_sub(1);
      res.status = 503;
      res.set_content("too many viewers\n", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    auto seen = std::make_shared<std::uint64_t>(0);
    auto first = std::make_shared<bool>(true);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, seen, first](size_t, httplib::DataSink& sink) {
          std::string out = *first ? "retry: 1000\n\n" : "";
          *first = false;
          std::vector<EventHub::Event> events;
          if (!events_->Next(seen.get(), &events, std::chrono::milliseconds(1000))) return false;
          if (events.empty()) out += "event: ping\ndata: {}\n\n";
          for (const auto& [name, data] : events) out += "event: " + name + "\ndata: " + data + "\n\n";
          return sink.write(out.data(), out.size());
        },
        [this](bool) { viewers_.fetch_sub(1); });
  });
}

ViewServer::~ViewServer() { Stop(); }

Result<std::unique_ptr<ViewServer>> ViewServer::Start(const ServeOptions& options, std::string page,
                                                      EventHub* events, std::vector<PostRoute> posts,
                                                      std::vector<GetRoute> gets) {
  if (options.port < 0 || options.port > 65535) return Status::InvalidArgument("port must be 0-65535");
  if (!IsLoopback(options.bind) && options.token.size() < kMinTokenLength) {
    return Status::InvalidArgument("the view is served on loopback only unless a token of at least " +
                                   std::to_string(kMinTokenLength) + " characters is given (bind " + options.bind + ")");
  }
  std::unique_ptr<ViewServer> s(new ViewServer(options, std::move(page), events));
  httplib::Server& http = *s->http_;
  http.set_payload_max_length(kMaxRequestBody);
  http.set_read_timeout(5, 0);
  http.set_write_timeout(5, 0);
  const std::string token = options.token;
  http.set_pre_routing_handler([token](const httplib::Request& req, httplib::Response& res) {
    if (Authorized(req, token)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("forbidden: this view needs its token\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  const ViewServer* self = s.get();
  if (!s->page_.empty()) {
    http.Get("/", [self](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_header("X-Content-Type-Options", "nosniff");
      std::lock_guard<std::mutex> lock(self->page_mu_);
      res.set_content(self->page_, "text/html; charset=utf-8");
    });
  }
  for (GetRoute& route : gets) {
    http.Get(route.pattern, [handle = std::move(route.handle)](const httplib::Request& req, httplib::Response& res) {
      std::vector<std::string> groups;
      for (size_t i = 1; i < req.matches.size(); ++i) groups.push_back(req.matches[i].str());
      GetRoute::Reply reply = handle(groups);
      res.status = reply.status;
      res.set_header("Cache-Control", "no-store");
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_content(std::move(reply.body), reply.type);
    });
  }
  if (events != nullptr) s->ServeEvents();
  for (PostRoute& route : posts) {
    http.Post(route.path, [handle = std::move(route.handle)](const httplib::Request& req, httplib::Response& res) {
      if (req.get_header_value("X-Virep") != "1") {
        res.status = 403;
        res.set_content("{\"error\":\"requests need the header X-Virep: 1\"}", "application/json");
        return;
      }
      auto [code, body] = handle(req.body);
      res.status = code;
      res.set_header("Cache-Control", "no-store");
      res.set_content(body, "application/json");
    });
  }
  http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content("error " + std::to_string(res.status) + "\n", "text/plain");
  });
  const int port = options.port == 0 ? http.bind_to_any_port(options.bind) : (http.bind_to_port(options.bind, options.port) ? options.port : -1);
  if (port <= 0) return Status::IoError("cannot listen on " + options.bind + ":" + std::to_string(options.port));
  s->port_ = port;
  s->thread_ = std::thread([&http] { http.listen_after_bind(); });
  return s;
}

std::string ViewServer::url() const {
  const bool v6 = options_.bind.find(':') != std::string::npos;
  std::string url = "http://" + (v6 ? "[" + options_.bind + "]" : options_.bind) + ":" + std::to_string(port_) + "/";
  if (!options_.token.empty()) url += "?token=" + options_.token;
  return url;
}

void ViewServer::SetPage(std::string page) {
  std::lock_guard<std::mutex> lock(page_mu_);
  page_ = std::move(page);
}

void ViewServer::Stop() {
  if (events_ != nullptr) events_->Close();  // Wakes the event streams, which then end.
  if (http_) http_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace virep::viewer
