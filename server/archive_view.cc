#include "server/archive_view.h"

#include <ctime>

#include <nlohmann/json.hpp>

#include "client/cli/archive_cmd.h"

namespace virep::server {

namespace {

constexpr size_t kMaxPage = size_t{256} << 20;

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Date(double unix_seconds) {
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

viewer::GetRoute::Reply Text(int status, const std::string& text) {
  return {status, "text/plain; charset=utf-8", text};
}

}  // namespace

std::string ArchiveIndexHtml(const std::string& list_json, const std::string& token) {
  const nlohmann::json j = nlohmann::json::parse(list_json, nullptr, false);
  std::string rows;
  const std::string query = token.empty() ? "" : "?token=" + Escape(token);
  if (j.is_object() && j.contains("demonstrations") && j["demonstrations"].is_array()) {
    for (const auto& d : j["demonstrations"]) {
      const std::string id = std::to_string(d.value("id", 0));
      rows += "<tr><td><a href=\"review/" + id + query + "\">" + id + "</a></td><td>" +
              Escape(Date(d.value("started", 0.0))) + "</td><td>" + Escape(d.value("operator", "")) + "</td><td>" +
              Escape(d.contains("scene") ? d["scene"].value("name", "") : "") + "</td><td>" +
              std::to_string(d.value("samples", 0L)) + "</td><td>" + Escape(d.value("status", "")) + "</td><td>" +
              Escape(d.value("source", "")) + "</td></tr>\n";
    }
  }
  return "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>ViRep archive</title>"
         "<style>body{font:14px system-ui,sans-serif;margin:20px}td,th{padding:3px 10px;text-align:left}"
         "tr:nth-child(even){background:#f3f4f6}</style></head><body><h1>ViRep archive</h1>"
         "<p>Each demonstration opens in the 3D review (scene, DLO, contacts, force, runs and skills).</p>"
         "<table><tr><th>id</th><th>started (UTC)</th><th>operator</th><th>scene</th><th>samples</th>"
         "<th>status</th><th>source</th></tr>\n" +
         rows + "</table></body></html>\n";
}

Result<std::unique_ptr<viewer::ViewServer>> StartArchiveView(const std::string& db, const viewer::ServeOptions& options) {
  const std::string token = options.token;
  std::vector<viewer::GetRoute> gets = {
      {"/", [db, token](const std::vector<std::string>&) {
         const cli::CapturedCommand c = cli::RunArchiveCommandCaptured({"list", "--json", "--db", db}, "view", kMaxPage);
         if (c.exit_code != 0) return Text(500, c.errors);
         return viewer::GetRoute::Reply{200, "text/html; charset=utf-8", ArchiveIndexHtml(c.output, token)};
       }},
      {R"(/review/(\d{1,18}))", [db](const std::vector<std::string>& groups) {
         const cli::CapturedCommand c =
             cli::RunArchiveCommandCaptured({"view", groups.at(0), "--report", "-", "--db", db}, "view", kMaxPage);
         if (c.exit_code == 2) return Text(404, c.errors);
         if (c.exit_code != 0) return Text(500, c.errors);
         return viewer::GetRoute::Reply{200, "text/html; charset=utf-8", c.output};
       }}};
  return viewer::ViewServer::Start(options, "", nullptr, {}, std::move(gets));
}

}  // namespace virep::server
