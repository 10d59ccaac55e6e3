// virep-server's view of its archive (issue 13): an index of the stored demonstrations at "/"
// and the review page of each at "/review/ID", served like the station's view (loopback by
// default; another address only with a token). Pages are built by the archive command
// `archive view ID --report -` on the server's file, as a remote call would.
#pragma once

#include <memory>
#include <string>

#include "client/viewer/http_view.h"
#include "common/base/status.h"

namespace virep::server {

Result<std::unique_ptr<viewer::ViewServer>> StartArchiveView(const std::string& db, const viewer::ServeOptions& options);

/// The index page from `virep archive list --json` output; links carry `token` when not empty.
std::string ArchiveIndexHtml(const std::string& list_json, const std::string& token);

}  // namespace virep::server
