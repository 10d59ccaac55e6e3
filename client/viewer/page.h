// The 3D view's page (client/viewer/page): the template, the bundled script (three.js inside)
// and a review document put together.
#pragma once

#include <string>
#include <string_view>

namespace virep::viewer {

/// The review page of a "virep-review/1" document, everything inline: it opens from a file,
/// with no server and no network.
std::string ReviewPage(std::string_view review_json);

}  // namespace virep::viewer
