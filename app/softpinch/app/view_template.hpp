// The viewer's page template, compiled into the library: either generated from viewer/
// at build time (viewer/build.mjs writes the source) or, in a build without the viewer,
// view_template_missing.cpp, which holds no page and says what was missing.
#pragma once

#include <cstddef>

namespace softpinch::app::view_template {

// The page, in pieces (a compiler's string literals have a size limit); no pieces when
// the build has no viewer.
extern const char* const kChunks[];
extern const std::size_t kChunkCount;
// Empty when the page is there; else one line saying what was missing at configure time.
extern const char* const kMissingReason;

}  // namespace softpinch::app::view_template
