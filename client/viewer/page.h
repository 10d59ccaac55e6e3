// The 3D view's page (client/viewer/page): the template, the bundled script (three.js inside)
// and a document put together.
#pragma once

#include <string>
#include <string_view>

namespace virep::viewer {

/// The view page of a document ("virep-review/1": a stored demonstration; "virep-live/1": a
/// station's scene, its frames then come as server-sent events), everything inline: a review
/// opens from a file, with no server and no network.
std::string ViewPage(std::string_view review_json);

}  // namespace virep::viewer
