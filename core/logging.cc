#include "core/logging.h"

#include <stdexcept>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace uwsfm {

void InitLogging(std::string_view level_name) {
  const spdlog::level::level_enum level = spdlog::level::from_str(std::string(level_name));
  // from_str answers "off" for names it does not know; accept "off" only when asked for.
  if (level == spdlog::level::off && level_name != "off") {
    throw std::invalid_argument("unknown log level '" + std::string(level_name) +
                                "' (trace, debug, info, warn, error, critical, off)");
  }
  static const auto logger = [] {
    auto stderr_logger = spdlog::stderr_color_mt("uwsfm");
    stderr_logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    spdlog::set_default_logger(stderr_logger);
    return stderr_logger;
  }();
  logger->set_level(level);
}

}  // namespace uwsfm
