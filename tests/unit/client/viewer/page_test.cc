#include "client/viewer/page.h"

#include <gtest/gtest.h>

namespace virep::viewer {
namespace {

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// The document goes into the page's data element, the script into the module element, both once.
TEST(ViewPageTest, FillsTheTemplateOnce) {
  const std::string page = ViewPage(R"({"format":"virep-review/1","demo":"d"})");
  EXPECT_EQ(page.find("{{VIREP_DATA}}"), std::string::npos);
  EXPECT_EQ(page.find("{{VIREP_SCRIPT}}"), std::string::npos);
  const std::string data = R"(<script id="virep-data" type="application/json">{"format":"virep-review/1","demo":"d"}</script>)";
  EXPECT_EQ(Count(page, data), 1u);
  EXPECT_EQ(Count(page, "<script type=\"module\">"), 1u);
  // three.js is inside (no network, no files): its revision constant is in the bundle.
  EXPECT_NE(page.find("WebGLRenderer"), std::string::npos);
  EXPECT_GT(page.size(), 300000u);
}

// A demonstration or scene name is user text: it cannot close the data element, open a comment
// or inject a script, and it reads back as the same JSON string.
TEST(ViewPageTest, UserTextCannotLeaveTheDataElement) {
  const std::string hostile = R"({"demo":"</script><script>alert(1)</script><!--"})";
  const std::string page = ViewPage(hostile);
  const size_t begin = page.find(R"(<script id="virep-data" type="application/json">)");
  ASSERT_NE(begin, std::string::npos);
  const size_t body = page.find('>', begin) + 1;
  const size_t end = page.find("</script>", body);
  EXPECT_EQ(page.substr(body, end - body),
            R"({"demo":"\u003c/script>\u003cscript>alert(1)\u003c/script>\u003c!--"})");
  EXPECT_EQ(Count(page, "alert(1)"), 1u);
}

}  // namespace
}  // namespace virep::viewer
