#include "core/mapping/ply.h"

#include <bit>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>

namespace vantage::mapping {

namespace {

constexpr std::size_t kRecordBytes =
    3 * sizeof(float) + sizeof(std::uint16_t) + sizeof(std::int32_t);
static_assert(kRecordBytes == 18, "PLY vertex record: 3 floats, ushort, int");
static_assert(std::endian::native == std::endian::little,
              "binary_little_endian PLY is written from memory as is");

}  // namespace

LabelledCloud LabelledCloud::subset(std::int32_t instance_id) const {
  LabelledCloud out;
  out.labels = labels;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (instance[i] != instance_id) continue;
    out.points.push_back(points[i]);
    out.label.push_back(label[i]);
    out.instance.push_back(instance[i]);
  }
  return out;
}

void writePly(std::ostream& out, const LabelledCloud& cloud) {
  const std::size_t n = cloud.points.size();
  out << "ply\nformat binary_little_endian 1.0\ncomment vantage dense cloud\n";
  for (std::size_t i = 0; i < cloud.labels.size(); ++i) {
    out << "comment label " << i << ' ' << cloud.labels[i] << '\n';
  }
  out << "element vertex " << n << '\n'
      << "property float x\nproperty float y\nproperty float z\n"
      << "property ushort label\nproperty int instance\nend_header\n";
  // Records are packed in chunks so that a large cloud costs a few big writes.
  constexpr std::size_t kChunk = 4096;
  std::vector<char> buf(kChunk * kRecordBytes);
  for (std::size_t start = 0; start < n; start += kChunk) {
    const std::size_t count = std::min(kChunk, n - start);
    char* w = buf.data();
    for (std::size_t i = start; i < start + count; ++i) {
      const float xyz[3] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z()};
      const std::uint16_t l = i < cloud.label.size() ? cloud.label[i] : 0;
      const std::int32_t inst = i < cloud.instance.size() ? cloud.instance[i] : kBackgroundInstance;
      std::memcpy(w, xyz, sizeof(xyz));
      std::memcpy(w + 12, &l, sizeof(l));
      std::memcpy(w + 14, &inst, sizeof(inst));
      w += kRecordBytes;
    }
    out.write(buf.data(), static_cast<std::streamsize>(count * kRecordBytes));
  }
}

std::string readPly(std::istream& in, LabelledCloud& cloud) {
  cloud = LabelledCloud{};
  std::string line;
  if (!std::getline(in, line) || line != "ply") return "not a PLY file (no 'ply' magic line)";
  std::size_t n = 0;
  bool have_count = false, binary_le = false;
  std::vector<std::string> props;
  while (std::getline(in, line)) {
    if (line == "end_header") break;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      binary_le = fmt == "binary_little_endian";
    } else if (word == "comment") {
      std::string what;
      std::size_t index = 0;
      std::string name;
      if (ls >> what >> index >> name && what == "label") {
        if (cloud.labels.size() <= index) cloud.labels.resize(index + 1);
        cloud.labels[index] = name;
      }
    } else if (word == "element") {
      std::string what;
      ls >> what >> n;
      if (what != "vertex") return "unexpected element '" + what + "'";
      have_count = true;
    } else if (word == "property") {
      std::string type, name;
      ls >> type >> name;
      props.push_back(type + " " + name);
    }
  }
  if (line != "end_header") return "header has no end_header line";
  if (!binary_le) return "only binary_little_endian PLY is read";
  if (!have_count) return "header has no vertex element";
  const std::vector<std::string> expected = {"float x", "float y", "float z", "ushort label",
                                             "int instance"};
  if (props != expected) return "vertex properties are not x, y, z, label, instance";
  cloud.points.resize(n);
  cloud.label.resize(n);
  cloud.instance.resize(n);
  char rec[kRecordBytes];
  for (std::size_t i = 0; i < n; ++i) {
    if (!in.read(rec, kRecordBytes)) {
      return "file ends after " + std::to_string(i) + " of " + std::to_string(n) + " vertices";
    }
    float xyz[3];
    std::memcpy(xyz, rec, sizeof(xyz));
    cloud.points[i] = Vec3f(xyz[0], xyz[1], xyz[2]);
    std::memcpy(&cloud.label[i], rec + 12, sizeof(std::uint16_t));
    std::memcpy(&cloud.instance[i], rec + 14, sizeof(std::int32_t));
  }
  return "";
}

}  // namespace vantage::mapping
