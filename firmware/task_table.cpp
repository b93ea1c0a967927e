#include "firmware/task_table.h"

namespace vantage {

const TaskRow* findTask(const std::string& name) {
  for (const auto* table : {&taskTable(), &simTaskTable()}) {
    for (const TaskRow& r : *table) {
      if (name == r.name) return &r;
    }
  }
  return nullptr;
}

}  // namespace vantage
