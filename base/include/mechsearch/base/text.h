// printf-style text appended to a string, for the tables commands print.
#pragma once

#include <string>

namespace mechsearch {

// appends the text `format` makes of the arguments, as std::printf would print it (any length)
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void AppendFormat(std::string& out, const char* format, ...);

}  // namespace mechsearch
