// AppendFormat: printf's text, appended, of any length.
#include <gtest/gtest.h>

#include "mechsearch/base/text.h"

namespace mechsearch {
namespace {

TEST(AppendFormat, AppendsWhatPrintfWouldPrintOfAnyLength) {
  std::string out = "head ";
  AppendFormat(out, "%5.2f|%-4s|%d", 3.14159, "ab", 42);
  EXPECT_EQ(out, "head  3.14|ab  |42");
  // longer than any fixed buffer
  const std::string wide(3000, 'x');
  AppendFormat(out, "[%s]", wide.c_str());
  EXPECT_EQ(out.size(), std::string("head  3.14|ab  |42").size() + 3002);
  EXPECT_EQ(out.substr(out.size() - 3), "xx]");
  // nothing to print appends nothing
  const std::string before = out;
  AppendFormat(out, "%s", "");
  EXPECT_EQ(out, before);
}

}  // namespace
}  // namespace mechsearch
