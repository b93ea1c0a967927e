#include "core/mapping/ply.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

namespace vantage::mapping {
namespace {

LabelledCloud sample() {
  LabelledCloud c;
  c.labels = {"background", "chair"};
  c.points = {{1.0f, 2.0f, 3.0f}, {-0.5f, 0.25f, 0.125f}, {10.0f, -20.0f, 0.0f}};
  c.label = {0, 1, 1};
  c.instance = {kBackgroundInstance, 7, 7};
  return c;
}

TEST(Ply, WritesBinaryLittleEndianWithLabelAndInstanceFields) {
  std::ostringstream out;
  writePly(out, sample());
  const std::string s = out.str();
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment vantage dense cloud\n"
      "comment label 0 background\ncomment label 1 chair\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property ushort label\nproperty int instance\nend_header\n";
  ASSERT_EQ(s.substr(0, header.size()), header);
  ASSERT_EQ(s.size(), header.size() + 3 * 18);
  const char* rec = s.data() + header.size() + 18;  // the second vertex
  float xyz[3];
  std::uint16_t label;
  std::int32_t instance;
  std::memcpy(xyz, rec, 12);
  std::memcpy(&label, rec + 12, 2);
  std::memcpy(&instance, rec + 14, 4);
  EXPECT_EQ(xyz[0], -0.5f);
  EXPECT_EQ(xyz[1], 0.25f);
  EXPECT_EQ(xyz[2], 0.125f);
  EXPECT_EQ(label, 1);
  EXPECT_EQ(instance, 7);
}

TEST(Ply, RoundTripsThroughReadPly) {
  const LabelledCloud in = sample();
  std::stringstream io;
  writePly(io, in);
  LabelledCloud out;
  ASSERT_EQ(readPly(io, out), "");
  EXPECT_EQ(out.points, in.points);
  EXPECT_EQ(out.label, in.label);
  EXPECT_EQ(out.instance, in.instance);
  EXPECT_EQ(out.labels, in.labels);
  const LabelledCloud chair = out.subset(7);
  EXPECT_EQ(chair.size(), 2u);
  EXPECT_EQ(out.subset(kBackgroundInstance).size(), 1u);
}

TEST(Ply, WritesAnEmptyCloud) {
  std::stringstream io;
  writePly(io, LabelledCloud{});
  LabelledCloud out;
  EXPECT_EQ(readPly(io, out), "");
  EXPECT_EQ(out.size(), 0u);
}

TEST(Ply, ReadPlyNamesWhatIsWrong) {
  std::stringstream io;
  writePly(io, sample());
  std::string s = io.str();
  s.resize(s.size() - 5);
  std::istringstream truncated(s);
  LabelledCloud out;
  EXPECT_EQ(readPly(truncated, out), "file ends after 2 of 3 vertices");
  std::istringstream ascii("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n");
  EXPECT_EQ(readPly(ascii, out), "only binary_little_endian PLY is read");
  std::istringstream junk("solid cube\n");
  EXPECT_EQ(readPly(junk, out), "not a PLY file (no 'ply' magic line)");
}

}  // namespace
}  // namespace vantage::mapping
