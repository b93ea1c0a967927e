// Reads TSPLIB asymmetric TSP problems (TYPE: ATSP, EDGE_WEIGHT_FORMAT: FULL_MATRIX) from a
// stream, for vantage-atsp and the solver's tests. Numbers may wrap across lines; the diagonal
// holds a "forbidden" marker whose value differs between files and is ignored.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

#include "core/planning/atsp.h"

namespace vantage::planning {

struct TsplibProblem {
  std::string name;
  CostMatrix costs;
};

struct TsplibParse {
  std::optional<TsplibProblem> problem;
  std::string error;  // what was wrong and where ("line 7: ..."), empty on success
};

TsplibParse parseTsplibAtsp(std::istream& in);

}  // namespace vantage::planning
