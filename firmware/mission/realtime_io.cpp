#include <stdexcept>

#include "firmware/mission/platform_io.h"

namespace vantage {

std::unique_ptr<PlatformIo> makeRealtimeIo(const VantageConfig& cfg, EventLog&) {
  throw std::runtime_error("platform " + cfg.mission.platform +
                           ": the realtime platform I/O is not built yet");
}

}  // namespace vantage
