// Binary PLY export of the dense clouds (background.ply, objects/<id>_<label>.ply): x, y, z as
// float, a label index and an instance id per point; label names are listed as header comments.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/geometry/types.h"

namespace vantage::mapping {

constexpr std::int32_t kBackgroundInstance = -1;

struct LabelledCloud {
  std::vector<Vec3f> points;           // world frame (m)
  std::vector<std::uint16_t> label;    // per point: index into labels
  std::vector<std::int32_t> instance;  // per point: object model id, kBackgroundInstance
  std::vector<std::string> labels;     // label names; labels[0] is "background"

  std::size_t size() const { return points.size(); }
  // The points of one instance (kBackgroundInstance: the background), labels kept.
  LabelledCloud subset(std::int32_t instance_id) const;
};

// Writes `cloud` as binary little-endian PLY:
//   element vertex N: float x, float y, float z, ushort label, int instance
// with one "comment label <index> <name>" line per label. Errors show in the stream's state.
void writePly(std::ostream& out, const LabelledCloud& cloud);

// Reads what writePly wrote (and any binary little-endian PLY with those five vertex
// properties, in that order). Returns "" on success, else what was wrong.
std::string readPly(std::istream& in, LabelledCloud& cloud);

}  // namespace vantage::mapping
