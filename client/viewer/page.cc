#include "client/viewer/page.h"

namespace virep::viewer {

namespace assets {
extern const std::string_view kPageHtml;
extern const std::string_view kViewScript;
}  // namespace assets

namespace {

constexpr std::string_view kDataMark = "{{VIREP_DATA}}";
constexpr std::string_view kScriptMark = "{{VIREP_SCRIPT}}";

// JSON inside <script>: '<' only occurs in strings, where \u003c means the same and cannot
// close the element or open a comment.
void AppendScriptSafeJson(std::string_view json, std::string* out) {
  for (char c : json) {
    if (c == '<') {
      out->append("\\u003c");
    } else {
      out->push_back(c);
    }
  }
}

}  // namespace

std::string ViewPage(std::string_view review_json) {
  const std::string_view page = assets::kPageHtml;
  const size_t data = page.find(kDataMark), script = page.find(kScriptMark);
  std::string out;
  out.reserve(page.size() + assets::kViewScript.size() + review_json.size() + review_json.size() / 16);
  // Marks in template order (data, then script), each filled once; what is inserted is never scanned.
  out.append(page.substr(0, data));
  AppendScriptSafeJson(review_json, &out);
  out.append(page.substr(data + kDataMark.size(), script - data - kDataMark.size()));
  out.append(assets::kViewScript);
  out.append(page.substr(script + kScriptMark.size()));
  return out;
}

}  // namespace virep::viewer
