#pragma once

#include <string_view>

#include <spdlog/spdlog.h>

namespace uwsfm {

// Log through spdlog (spdlog::info, spdlog::warn, ...): messages go to stderr, so stdout stays
// free for the tables a command prints. The level names are spdlog's: trace, debug, info,
// warn, error, critical, off. Throws std::invalid_argument for an unknown name.
void InitLogging(std::string_view level = "info");

}  // namespace uwsfm
