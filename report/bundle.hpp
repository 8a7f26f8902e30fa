// The page's JavaScript: web/src bundled by esbuild at build time into a
// generated source file (report/CMakeLists.txt, web/build.mjs), so the
// program needs no file beside it to write a report.
#pragma once

#include <string>

namespace lockworm::report::detail {

std::string page_script();

}  // namespace lockworm::report::detail
