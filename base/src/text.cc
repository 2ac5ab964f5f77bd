#include "mechsearch/base/text.h"

#include <cstdarg>
#include <cstdio>

namespace mechsearch {

void AppendFormat(std::string& out, const char* format, ...) {
  // the length first, then the text into its place
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const size_t at = out.size();
    out.resize(at + static_cast<size_t>(n) + 1);
    std::vsnprintf(out.data() + at, static_cast<size_t>(n) + 1, format, again);
    out.resize(at + static_cast<size_t>(n));
  }
  va_end(again);
}

}  // namespace mechsearch
