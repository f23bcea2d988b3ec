// The page template of a build without the viewer (SOFTPINCH_BUILD_VIEWER off): no page,
// and the reason, set by CMake, that `softpinch view` prints.
#include "softpinch/app/view_template.hpp"

#ifndef SOFTPINCH_VIEWER_MISSING
#define SOFTPINCH_VIEWER_MISSING "this softpinch was built without the viewer"
#endif

namespace softpinch::app::view_template {

const char* const kChunks[] = {nullptr};
const std::size_t kChunkCount = 0;
const char* const kMissingReason = SOFTPINCH_VIEWER_MISSING;

}  // namespace softpinch::app::view_template
