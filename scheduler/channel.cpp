#include "scheduler/channel.h"

namespace vantage::sched {

WriterContext& currentWriter() {
  thread_local WriterContext ctx;
  return ctx;
}

}  // namespace vantage::sched
