#include "tools/sim/sdf.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <sstream>

namespace vantage::sim {
namespace fs = std::filesystem;
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string name(const xmlNode* n) { return reinterpret_cast<const char*>(n->name); }

std::string text(const xmlNode* n) {
  xmlChar* c = xmlNodeGetContent(n);
  std::string s = c ? reinterpret_cast<const char*>(c) : "";
  xmlFree(c);
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string attr(const xmlNode* n, const char* key) {
  xmlChar* c = xmlGetProp(n, reinterpret_cast<const xmlChar*>(key));
  std::string s = c ? reinterpret_cast<const char*>(c) : "";
  xmlFree(c);
  return s;
}

std::vector<const xmlNode*> children(const xmlNode* n) {
  std::vector<const xmlNode*> out;
  for (const xmlNode* c = n->children; c; c = c->next) {
    if (c->type == XML_ELEMENT_NODE) out.push_back(c);
  }
  return out;
}

const xmlNode* child(const xmlNode* n, const char* key) {
  for (const xmlNode* c : children(n)) {
    if (name(c) == key) return c;
  }
  return nullptr;
}

// One parsed SDF/XML document with its file name, kept alive while its nodes are in use.
struct Doc {
  std::string file;
  xmlDoc* doc = nullptr;
  ~Doc() {
    if (doc) xmlFreeDoc(doc);
  }
};

// Elements of SDF that carry nothing for geometry; they are accepted and skipped. Anything not
// here and not interpreted is an error, so that a typo or an unsupported construct is seen.
const std::set<std::string>& skipped() {
  static const std::set<std::string> s = {"light",
                                          "physics",
                                          "scene",
                                          "gui",
                                          "plugin",
                                          "spherical_coordinates",
                                          "gravity",
                                          "magnetic_field",
                                          "atmosphere",
                                          "wind",
                                          "state",
                                          "inertial",
                                          "material",
                                          "sensor",
                                          "joint",
                                          "self_collide",
                                          "kinematic",
                                          "enable_wind",
                                          "frame",
                                          "surface",
                                          "laser_retro",
                                          "max_contacts",
                                          "transparency",
                                          "cast_shadows",
                                          "meta",
                                          "visibility_flags",
                                          "audio_sink",
                                          "audio_source",
                                          "battery",
                                          "projector",
                                          "velocity_decay",
                                          "must_be_base_link",
                                          "allow_auto_disable",
                                          "population",
                                          "road",
                                          "actor",
                                          "placement_frame",
                                          "gripper",
                                          "particle_emitter",
                                          "light_direction",
                                          "lighting",
                                          "collision",
                                          "density",
                                          "auto_inertia",
                                          "enable_collision",
                                          "urdf",
                                          "experimental"};
  return s;
}

class Loader {
 public:
  Loader(const SdfOptions& opt) : opt_(opt) {}

  struct Model {
    std::string name;
    Mesh mesh;
  };
  std::vector<Model> models;

  void loadWorld(const std::string& file) {
    auto doc = parse(file);
    const xmlNode* root = xmlDocGetRootElement(doc->doc);
    if (!root || name(root) != "sdf") fail(*doc, root, "the root element must be <sdf>");
    world_dir_ = fs::path(file).parent_path().string();
    const xmlNode* world = child(root, "world");
    if (!world) {
      // A bare model file used as a world.
      const xmlNode* m = child(root, "model");
      if (!m) fail(*doc, root, "<sdf> has neither <world> nor <model>");
      loadTopModel(*doc, m, Pose3::Identity(), "", fs::path(file).parent_path().string());
      return;
    }
    for (const xmlNode* c : children(world)) {
      const std::string n = name(c);
      if (n == "model") {
        loadTopModel(*doc, c, Pose3::Identity(), "", world_dir_);
      } else if (n == "include") {
        loadInclude(*doc, c, Pose3::Identity(), nullptr);
      } else if (!skipped().count(n)) {
        fail(*doc, c, "unknown element <" + n + "> in <world>");
      }
    }
  }

 private:
  std::shared_ptr<Doc> parse(const std::string& file) {
    auto d = std::make_shared<Doc>();
    d->file = file;
    d->doc = xmlReadFile(file.c_str(), nullptr,
                         XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!d->doc) {
      const xmlError* e = xmlGetLastError();
      std::ostringstream m;
      m << file;
      if (e && e->line > 0) m << ":" << e->line;
      m << ": bad XML";
      if (e && e->message) {
        std::string msg = e->message;
        while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
        m << ": " << msg;
      }
      if (!fs::exists(file)) m << " (the file does not exist)";
      throw SdfError(m.str());
    }
    docs_.push_back(d);
    return d;
  }

  [[noreturn]] void fail(const Doc& d, const xmlNode* n, const std::string& msg) const {
    std::ostringstream m;
    m << d.file;
    if (n) m << ":" << xmlGetLineNo(n) << ": <" << name(n) << ">";
    m << ": " << msg;
    throw SdfError(m.str());
  }

  std::vector<double> numbers(const Doc& d, const xmlNode* n, std::size_t count) const {
    std::istringstream in(text(n));
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    if (!in.eof() || v.size() != count) {
      fail(d, n, "expected " + std::to_string(count) + " numbers, got '" + text(n) + "'");
    }
    return v;
  }

  Pose3 pose(const Doc& d, const xmlNode* parent) const {
    const xmlNode* p = child(parent, "pose");
    if (!p) return Pose3::Identity();
    const std::string t = text(p);
    if (t.empty()) return Pose3::Identity();
    std::vector<double> v = numbers(d, p, 6);
    if (attr(p, "degrees") == "true") {
      for (int i = 3; i < 6; ++i) v[i] *= kPi / 180.0;
    }
    return poseFromXyzRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
  }

  // model://NAME/rest → the folder of NAME on the model path (case-insensitive fallback).
  std::string resolveUri(const Doc& d, const xmlNode* n, const std::string& uri,
                         const std::string& base_dir) const {
    std::string path;
    if (uri.rfind("model://", 0) == 0) {
      const std::string rest = uri.substr(8);
      for (const std::string& mp : opt_.model_paths) {
        const std::string cand = resolveCaseInsensitive((fs::path(mp) / rest).string());
        if (!cand.empty()) return cand;
      }
      std::string where;
      for (const std::string& mp : opt_.model_paths) where += (where.empty() ? "" : ", ") + mp;
      fail(d, n, "cannot find '" + uri + "' on the model path [" + where + "]");
    } else if (uri.rfind("file://", 0) == 0) {
      path = uri.substr(7);
    } else {
      path = uri;
    }
    fs::path p(path);
    if (p.is_relative()) {
      // Relative paths resolve against the including file, then the world's folder.
      for (const std::string& b : {base_dir, world_dir_}) {
        const std::string cand = resolveCaseInsensitive((fs::path(b) / p).string());
        if (!cand.empty()) return cand;
      }
    } else {
      const std::string cand = resolveCaseInsensitive(p.string());
      if (!cand.empty()) return cand;
    }
    fail(d, n, "file '" + uri + "' not found");
  }

  void loadInclude(const Doc& d, const xmlNode* inc, const Pose3& T_W_parent, Model* into) {
    std::string uri, inc_name;
    Pose3 T = Pose3::Identity();
    bool has_pose = false;
    Vec3 scale = Vec3::Ones();
    for (const xmlNode* c : children(inc)) {
      const std::string n = name(c);
      if (n == "uri") {
        uri = text(c);
      } else if (n == "name") {
        inc_name = text(c);
      } else if (n == "pose") {
        T = pose(d, inc);
        has_pose = true;
      } else if (n == "scale") {
        const auto v = numbers(d, c, 3);
        scale = Vec3(v[0], v[1], v[2]);
      } else if (n != "static" && !skipped().count(n)) {
        fail(d, c, "unknown element <" + n + "> in <include>");
      }
    }
    if (uri.empty()) fail(d, inc, "<include> without <uri>");
    std::string dir = resolveUri(d, inc, uri, fs::path(d.file).parent_path().string());
    if (!fs::is_directory(dir)) fail(d, inc, "'" + uri + "' is not a model folder");
    std::string sdf_file = (fs::path(dir) / "model.sdf").string();
    const std::string config = resolveCaseInsensitive((fs::path(dir) / "model.config").string());
    if (!config.empty()) {
      auto cd = parse(config);
      const xmlNode* root = xmlDocGetRootElement(cd->doc);
      const xmlNode* s = root ? child(root, "sdf") : nullptr;
      if (s && !text(s).empty()) sdf_file = (fs::path(dir) / text(s)).string();
    }
    const std::string found = resolveCaseInsensitive(sdf_file);
    if (found.empty())
      fail(d, inc, "model '" + uri + "' has no " + fs::path(sdf_file).filename().string());
    auto md = parse(found);
    const xmlNode* root = xmlDocGetRootElement(md->doc);
    if (!root || name(root) != "sdf") fail(*md, root, "the root element must be <sdf>");
    const xmlNode* m = child(root, "model");
    if (!m) fail(*md, root, "<sdf> of an included model has no <model>");
    Pose3 T_S = Pose3::Identity();
    T_S.linear() = scale.asDiagonal();
    // The include's <pose> replaces the model's own (SDF semantics); without one, the
    // model's own pose applies.
    if (into) {
      loadModelInto(*md, m, T_W_parent * T * T_S, *into, dir, has_pose);
    } else {
      Model model;
      model.name = inc_name.empty() ? attr(m, "name") : inc_name;
      loadModelInto(*md, m, T_W_parent * T * T_S, model, dir, has_pose);
      models.push_back(std::move(model));
    }
  }

  void loadTopModel(const Doc& d, const xmlNode* m, const Pose3& T_W_parent,
                    const std::string& override_name, const std::string& dir) {
    Model model;
    model.name = override_name.empty() ? attr(m, "name") : override_name;
    loadModelInto(d, m, T_W_parent, model, dir, false);
    models.push_back(std::move(model));
  }

  void loadModelInto(const Doc& d, const xmlNode* m, const Pose3& T_W_parent, Model& model,
                     const std::string& dir, bool ignore_own_pose) {
    const Pose3 T_W_M = ignore_own_pose ? T_W_parent : T_W_parent * pose(d, m);
    for (const xmlNode* c : children(m)) {
      const std::string n = name(c);
      if (n == "link") {
        loadLink(d, c, T_W_M, model, dir);
      } else if (n == "model") {
        loadModelInto(d, c, T_W_M, model, dir, false);
      } else if (n == "include") {
        loadInclude(d, c, T_W_M, &model);
      } else if (n == "pose" || n == "static" || n == "allow_auto_disable" || skipped().count(n)) {
        continue;
      } else {
        fail(d, c, "unknown element <" + n + "> in <model>");
      }
    }
  }

  void loadLink(const Doc& d, const xmlNode* link, const Pose3& T_W_M, Model& model,
                const std::string& dir) {
    const Pose3 T_W_L = T_W_M * pose(d, link);
    bool any_visual = false;
    for (const xmlNode* c : children(link)) {
      const std::string n = name(c);
      if (n == "visual") {
        any_visual = true;
        loadGeometryOwner(d, c, T_W_L, model, dir);
      } else if (n != "pose" && n != "collision" && !skipped().count(n)) {
        fail(d, c, "unknown element <" + n + "> in <link>");
      }
    }
    if (!any_visual) {  // collision-only links still occupy space
      for (const xmlNode* c : children(link)) {
        if (name(c) == "collision") loadGeometryOwner(d, c, T_W_L, model, dir);
      }
    }
  }

  void loadGeometryOwner(const Doc& d, const xmlNode* v, const Pose3& T_W_L, Model& model,
                         const std::string& dir) {
    const Pose3 T = T_W_L * pose(d, v);
    const xmlNode* g = child(v, "geometry");
    if (!g) fail(d, v, "<" + name(v) + "> without <geometry>");
    for (const xmlNode* c : children(g)) {
      const std::string n = name(c);
      if (n == "box") {
        const xmlNode* s = child(c, "size");
        if (!s) fail(d, c, "<box> without <size>");
        const auto v3 = numbers(d, s, 3);
        const Vec3 h(v3[0] / 2, v3[1] / 2, v3[2] / 2);
        model.mesh.append(makeBox(-h, h), T);
      } else if (n == "cylinder") {
        const xmlNode* r = child(c, "radius");
        const xmlNode* l = child(c, "length");
        if (!r || !l) fail(d, c, "<cylinder> needs <radius> and <length>");
        const double rad = numbers(d, r, 1)[0], len = numbers(d, l, 1)[0];
        model.mesh.append(makeCylinder(Vec3(0, 0, -len / 2), Vec3(0, 0, len / 2), rad, rad, 24), T);
      } else if (n == "sphere") {
        const xmlNode* r = child(c, "radius");
        if (!r) fail(d, c, "<sphere> without <radius>");
        model.mesh.append(makeSphere(Vec3::Zero(), numbers(d, r, 1)[0], 10, 16), T);
      } else if (n == "plane") {
        Vec2 size(100, 100);
        if (const xmlNode* s = child(c, "size")) {
          const auto v2 = numbers(d, s, 2);
          size = Vec2(v2[0], v2[1]);
        }
        Vec3 normal = Vec3::UnitZ();
        if (const xmlNode* nn = child(c, "normal")) {
          const auto v3 = numbers(d, nn, 3);
          normal = Vec3(v3[0], v3[1], v3[2]).normalized();
        }
        Pose3 R = Pose3::Identity();
        R.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), normal).toRotationMatrix();
        model.mesh.append(
            makeBox(Vec3(-size.x() / 2, -size.y() / 2, -0.05), Vec3(size.x() / 2, size.y() / 2, 0)),
            T * R);
      } else if (n == "mesh") {
        const xmlNode* u = child(c, "uri");
        if (!u) fail(d, c, "<mesh> without <uri>");
        const std::string file = resolveUri(d, u, text(u), dir);
        Vec3 scale = Vec3::Ones();
        if (const xmlNode* s = child(c, "scale")) {
          const auto v3 = numbers(d, s, 3);
          scale = Vec3(v3[0], v3[1], v3[2]);
        }
        Mesh mesh;
        try {
          mesh = loadMeshFile(file);
        } catch (const SdfError& e) {
          fail(d, u, e.what());
        }
        Pose3 S = Pose3::Identity();
        S.linear() = scale.asDiagonal();
        model.mesh.append(mesh, T * S);
      } else if (n == "empty") {
        continue;
      } else {
        fail(d, c, "unsupported geometry <" + n + ">");
      }
    }
  }

  const SdfOptions& opt_;
  std::string world_dir_;
  std::vector<std::shared_ptr<Doc>> docs_;
};

void appendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, Mesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[i]];
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned k = 0; k < m->mNumVertices; ++k) {
      const aiVector3D v = T * m->mVertices[k];
      out.vertices.emplace_back(v.x, v.y, v.z);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines after triangulation
      out.addTriangle(base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) appendNode(scene, node->mChildren[c], T, out);
}

}  // namespace

bool globMatch(const std::string& pattern, const std::string& text) {
  const std::string p = lower(pattern), t = lower(text);
  std::size_t pi = 0, ti = 0, star = std::string::npos, mark = 0;
  while (ti < t.size()) {
    if (pi < p.size() && (p[pi] == '?' || p[pi] == t[ti])) {
      ++pi;
      ++ti;
    } else if (pi < p.size() && p[pi] == '*') {
      star = pi++;
      mark = ti;
    } else if (star != std::string::npos) {
      pi = star + 1;
      ti = ++mark;
    } else {
      return false;
    }
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

std::string resolveCaseInsensitive(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec)) return path;
  fs::path p(path);
  fs::path cur = p.is_absolute() ? p.root_path() : fs::path(".");
  for (const fs::path& part : p.relative_path()) {
    const fs::path exact = cur / part;
    if (fs::exists(exact, ec)) {
      cur = exact;
      continue;
    }
    if (!fs::is_directory(cur, ec)) return "";
    const std::string want = lower(part.string());
    bool found = false;
    for (const auto& e : fs::directory_iterator(cur, ec)) {
      if (lower(e.path().filename().string()) == want) {
        cur = e.path();
        found = true;
        break;
      }
    }
    if (!found) return "";
  }
  return cur.string();
}

Mesh loadMeshFile(const std::string& file) {
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) {
    throw SdfError(file + ": cannot load the mesh: " + importer.GetErrorString());
  }
  Mesh out;
  appendNode(scene, scene->mRootNode, aiMatrix4x4(), out);
  if (out.triangles.empty()) throw SdfError(file + ": the mesh has no triangles");
  return out;
}

void loadSdfWorld(const std::string& world_file, const SdfOptions& options, World& world) {
  Loader loader(options);
  loader.loadWorld(world_file);
  for (Loader::Model& m : loader.models) {
    if (m.mesh.triangles.empty()) continue;
    Aabb3 box;
    for (const Vec3f& v : m.mesh.vertices) box.extend(v.cast<double>());
    if (!options.W_bounds.empty()) {
      const Aabb3 grown = options.W_bounds.inflated(options.far_outside_m);
      if (intersection(box, grown).empty()) {
        if (options.warnings) {
          options.warnings->push_back("model '" + m.name +
                                      "' lies far outside the world bounds; ignored");
        }
        continue;
      }
    }
    std::string label = "background";
    bool target = false;
    for (const LabelRule& r : options.label_map) {
      if (globMatch(r.pattern, m.name)) {
        label = r.label;
        target = r.target;
        break;
      }
    }
    const int id = world.addInstance(m.name, label, target);
    world.addMesh(id, m.mesh);
  }
}

}  // namespace vantage::sim
