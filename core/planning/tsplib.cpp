// TSPLIB ATSP reader (see tsplib.h).
#include "core/planning/tsplib.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <istream>
#include <sstream>

namespace vantage::planning {
namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

TsplibParse fail(int line, const std::string& msg) {
  TsplibParse r;
  r.error = "line " + std::to_string(line) + ": " + msg;
  return r;
}

}  // namespace

TsplibParse parseTsplibAtsp(std::istream& in) {
  std::string name, type, weight_type = "EXPLICIT", format;
  long dimension = -1;
  std::string line;
  int line_no = 0;
  bool in_weights = false;
  while (!in_weights && std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    const std::string key_part = upper(trim(t.substr(0, t.find(':'))));
    if (key_part == "EOF") break;
    if (key_part == "EDGE_WEIGHT_SECTION") {
      in_weights = true;
      break;
    }
    const std::size_t colon = t.find(':');
    if (colon == std::string::npos) return fail(line_no, "expected 'KEY : VALUE', got '" + t + "'");
    const std::string value = trim(t.substr(colon + 1));
    if (key_part == "NAME") {
      name = value;
    } else if (key_part == "TYPE") {
      type = upper(value);
    } else if (key_part == "DIMENSION") {
      char* end = nullptr;
      dimension = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || dimension < 1 || dimension > 100000) {
        return fail(line_no,
                    "DIMENSION must be a whole number in [1, 100000], got '" + value + "'");
      }
    } else if (key_part == "EDGE_WEIGHT_TYPE") {
      weight_type = upper(value);
    } else if (key_part == "EDGE_WEIGHT_FORMAT") {
      format = upper(value);
    }
    // COMMENT, CAPACITY and other keys carry nothing the solver needs.
  }
  if (type != "ATSP" && type != "TSP") {
    return fail(line_no, "TYPE must be ATSP (or TSP), got '" + type + "'");
  }
  if (weight_type != "EXPLICIT") {
    return fail(line_no, "EDGE_WEIGHT_TYPE must be EXPLICIT, got '" + weight_type + "'");
  }
  if (format != "FULL_MATRIX") {
    return fail(line_no, "EDGE_WEIGHT_FORMAT must be FULL_MATRIX, got '" + format + "'");
  }
  if (dimension < 1) return fail(line_no, "DIMENSION is missing");
  if (!in_weights) return fail(line_no, "EDGE_WEIGHT_SECTION is missing");

  const int n = static_cast<int>(dimension);
  TsplibProblem problem{name, CostMatrix(n)};
  const long want = dimension * dimension;
  long got = 0;
  while (got < want && std::getline(in, line)) {
    ++line_no;
    std::istringstream tokens(line);
    std::string tok;
    while (got < want && tokens >> tok) {
      if (upper(tok) == "EOF") {
        return fail(line_no, "EDGE_WEIGHT_SECTION ends after " + std::to_string(got) + " of " +
                                 std::to_string(want) + " numbers");
      }
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') {
        return fail(line_no, "expected a number in EDGE_WEIGHT_SECTION, got '" + tok + "'");
      }
      const int from = static_cast<int>(got / dimension), to = static_cast<int>(got % dimension);
      problem.costs(from, to) = from == to ? 0.0 : v;
      ++got;
    }
  }
  if (got < want) {
    return fail(line_no, "EDGE_WEIGHT_SECTION ends after " + std::to_string(got) + " of " +
                             std::to_string(want) + " numbers");
  }
  TsplibParse r;
  r.problem = std::move(problem);
  return r;
}

}  // namespace vantage::planning
