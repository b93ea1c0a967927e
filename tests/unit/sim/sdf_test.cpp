#include "tools/sim/sdf.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/scene.h"

namespace vantage::sim {
namespace {
namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A COLLADA box of 100 × 50 × 75 cm from the origin, in centimetres, declared Y_UP (which Gazebo,
// and so we, ignore).
std::string colladaBoxCm() {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="0.01" name="centimeter"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box" name="box"><mesh>
      <source id="box-pos">
        <float_array id="box-pos-array" count="24">0 0 0 100 0 0 0 50 0 100 50 0 0 0 75 100 0 75 0 50 75 100 50 75</float_array>
        <technique_common><accessor source="#box-pos-array" count="8" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
      <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/>
        <p>0 2 3 0 3 1 4 5 7 4 7 6 0 1 5 0 5 4 2 6 7 2 7 3 0 4 6 0 6 2 1 3 7 1 7 5</p>
      </triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n" name="n">
    <instance_geometry url="#box"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

struct Fixture {
  std::string dir;
  Fixture() {
    dir = test::tempDir("sdf");
    const fs::path d(dir);
    write(d / "models/table_cm/model.config",
          "<?xml version=\"1.0\"?><model><name>table</name><sdf "
          "version=\"1.6\">model.sdf</sdf></model>");
    // The URI's case differs from the file on disk (meshes/table.dae).
    write(d / "models/table_cm/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><model name="table_cm"><static>true</static>
  <link name="link"><visual name="v"><geometry><mesh>
    <uri>model://table_cm/Meshes/Table.DAE</uri></mesh></geometry>
    <material><ambient>1 0 0 1</ambient></material></visual>
  <inertial><mass>1</mass></inertial></link></model></sdf>)");
    write(d / "models/table_cm/meshes/table.dae", colladaBoxCm());
    write(d / "models/crate/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><model name="crate"><link name="l"><pose>0 0 0.2 0 0 0</pose>
  <visual name="v"><geometry><box><size>0.4 0.4 0.4</size></box></geometry></visual>
</link></model></sdf>)");
    write(d / "world.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><world name="w">
  <physics type="ode"><max_step_size>0.001</max_step_size></physics>
  <light name="sun" type="directional"/>
  <include><uri>model://table_cm</uri><name>table_a</name><pose>2 1 0 0 0 1.5707963267948966</pose></include>
  <model name="wrapped"><pose>-3 0 0 0 0 0</pose>
    <include><uri>model://crate</uri><name>crate_in</name></include></model>
  <model name="pillar"><static>true</static><pose>0 -3 0 0 0 0</pose><link name="l">
    <visual name="v"><pose>0 0 1 0 0 0</pose><geometry><cylinder><radius>0.2</radius><length>2</length></cylinder></geometry></visual>
  </link></model>
  <model name="ball"><pose>1 -1 1 0 0 0</pose><link name="l"><collision name="c">
    <geometry><sphere><radius>0.3</radius></sphere></geometry></collision></link></model>
  <include><uri>model://crate</uri><name>far_crate</name><pose>1000 0 0 0 0 0</pose></include>
</world></sdf>)");
    write(d / "scene.yaml", R"(name: sdf_fixture
generator: sdf
size_x_m: 20
size_y_m: 20
height_m: 3
ceiling_m: 3
start: {x_m: 0, y_m: 0, yaw_deg: 0}
sdf:
  world_file: world.sdf
  model_paths: [models]
  label_map:
    - {pattern: "table*", label: table}
    - {pattern: "wrap*", label: crate, target: false}
)");
  }
  ~Fixture() { fs::remove_all(dir); }
};

const Instance* byName(const World& w, const std::string& name) {
  for (const Instance& i : w.instances()) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

void expectBox(const Aabb3& b, const Vec3& lo, const Vec3& hi, double tol = 1e-4) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b.min[a], lo[a], tol) << "axis " << a;
    EXPECT_NEAR(b.max[a], hi[a], tol) << "axis " << a;
  }
}

TEST(SimSdf, WorldWithModelIncludesAndACentimetreColladaMeshLoadsWithRightExtentsAndPoses) {
  Fixture f;
  const World w = buildWorld(loadScene(f.dir + "/scene.yaml"));
  const Instance* table = byName(w, "table_a");
  ASSERT_NE(table, nullptr);
  // 1 × 0.5 × 0.75 m (centimetres honoured, Y_UP ignored), turned 90° and moved to (2, 1).
  expectBox(table->W_box, Vec3(1.5, 1.0, 0.0), Vec3(2.0, 2.0, 0.75));
  EXPECT_EQ(table->label, "table");
  EXPECT_TRUE(table->target);
  // An <include> inside a <model>: the enclosing model's pose, the included model's link pose.
  const Instance* wrapped = byName(w, "wrapped");
  ASSERT_NE(wrapped, nullptr);
  expectBox(wrapped->W_box, Vec3(-3.2, -0.2, 0.0), Vec3(-2.8, 0.2, 0.4));
  EXPECT_EQ(wrapped->label, "crate");
  EXPECT_FALSE(wrapped->target);
  const Instance* pillar = byName(w, "pillar");
  ASSERT_NE(pillar, nullptr);
  expectBox(pillar->W_box, Vec3(-0.2, -3.2, 0.0), Vec3(0.2, -2.8, 2.0), 0.01);
  EXPECT_EQ(pillar->label, "background");
  const Instance* ball = byName(w, "ball");  // a collision-only link still occupies space
  ASSERT_NE(ball, nullptr);
  expectBox(ball->W_box, Vec3(0.7, -1.3, 0.7), Vec3(1.3, -0.7, 1.3), 0.01);
  // Far outside the 20 × 20 m bounds: ignored.
  EXPECT_EQ(byName(w, "far_crate"), nullptr);
  EXPECT_EQ(w.targets().size(), 1u);
  // And the mesh is there for rays: the table top at 0.75 m.
  RayHit hit;
  ASSERT_TRUE(w.intersect(Vec3f(1.75f, 1.5f, 2.0f), Vec3f(0, 0, -1), 0, 10, &hit));
  EXPECT_NEAR(hit.t, 1.25f, 1e-4f);
}

TEST(SimSdf, MissingMeshIsAnErrorNamingTheFileAndTheElement) {
  Fixture f;
  write(fs::path(f.dir) / "models/table_cm/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><model name="table_cm"><link name="link"><visual name="v"><geometry><mesh>
  <uri>model://table_cm/meshes/missing.dae</uri></mesh></geometry></visual></link></model></sdf>)");
  try {
    buildWorld(loadScene(f.dir + "/scene.yaml"));
    FAIL() << "expected an SdfError";
  } catch (const SdfError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("table_cm/model.sdf:3"), std::string::npos) << m;
    EXPECT_NE(m.find("<uri>"), std::string::npos) << m;
    EXPECT_NE(m.find("missing.dae"), std::string::npos) << m;
  }
}

TEST(SimSdf, BadXmlIsAnErrorNamingTheFileAndLine) {
  Fixture f;
  write(fs::path(f.dir) / "world.sdf",
        "<?xml version=\"1.0\"?>\n<sdf version=\"1.6\">\n<world name=\"w\">\n</sdf>\n");
  try {
    buildWorld(loadScene(f.dir + "/scene.yaml"));
    FAIL() << "expected an SdfError";
  } catch (const SdfError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("world.sdf:5"), std::string::npos) << m;  // where the parser gave up
    EXPECT_NE(m.find("bad XML"), std::string::npos) << m;
  }
}

TEST(SimSdf, UnknownElementIsAnErrorNamingTheFileAndTheElement) {
  Fixture f;
  write(fs::path(f.dir) / "models/crate/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><model name="crate">
  <frobnicate/>
</model></sdf>)");
  try {
    buildWorld(loadScene(f.dir + "/scene.yaml"));
    FAIL() << "expected an SdfError";
  } catch (const SdfError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("crate/model.sdf:3"), std::string::npos) << m;
    EXPECT_NE(m.find("<frobnicate>"), std::string::npos) << m;
  }
}

TEST(SimSdf, UnresolvableModelUriNamesTheModelPath) {
  Fixture f;
  write(fs::path(f.dir) / "world.sdf", R"(<?xml version="1.0"?>
<sdf version="1.6"><world name="w"><include><uri>model://nowhere</uri></include></world></sdf>)");
  try {
    buildWorld(loadScene(f.dir + "/scene.yaml"));
    FAIL() << "expected an SdfError";
  } catch (const SdfError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("model://nowhere"), std::string::npos) << m;
    EXPECT_NE(m.find("models"), std::string::npos) << m;
  }
}

TEST(SimSdf, ObjMeshWithScaleAndAFileUriRelativeToTheWorld) {
  Fixture f;
  const fs::path d(f.dir);
  // A unit tetrahedron-ish wedge, scaled by (2, 3, 0.5) in the SDF.
  write(d / "meshes/wedge.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  write(d / "world.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7"><world name="w"><model name="wedge"><static>1</static>
  <pose degrees="true">1 2 0 0 0 90</pose>
  <link name="l"><visual name="v"><geometry><mesh><uri>file://meshes/wedge.obj</uri>
    <scale>2 3 0.5</scale></mesh></geometry></visual></link></model></world></sdf>)");
  const World w = buildWorld(loadScene(f.dir + "/scene.yaml"));
  const Instance* wedge = byName(w, "wedge");
  ASSERT_NE(wedge, nullptr);
  EXPECT_EQ(wedge->triangle_count, 4u);
  // Scaled to 2 × 3 × 0.5, then turned 90° (x → y, y → −x) and moved to (1, 2).
  expectBox(wedge->W_box, Vec3(1 - 3, 2, 0), Vec3(1, 2 + 2, 0.5));
}

TEST(SimSdf, GlobMatchIsCaseInsensitiveWithStarAndQuestionMark) {
  EXPECT_TRUE(globMatch("chair*", "Chair_12"));
  EXPECT_TRUE(globMatch("*fork?ift*", "big_forklift_2"));
  EXPECT_FALSE(globMatch("chair*", "armchair"));
  EXPECT_TRUE(globMatch("*chair", "armchair"));
}

}  // namespace
}  // namespace vantage::sim
