#pragma once

#include <string_view>

namespace flockmap::monitor {

/// The live view's page: monitor/src/live_page.html, embedded in the binary at build time.
std::string_view live_page();

}  // namespace flockmap::monitor
