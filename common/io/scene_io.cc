#include "common/io/scene_io.h"

#include <fstream>
#include <sstream>

#include "common/base/sha256.h"
#include "common/io/internal/json_util.h"

namespace virep::io {

using internal::CheckKeys;
using internal::Json;
using internal::PathError;

namespace {

// Scene files are small; a cap keeps a hostile or mistaken input from exhausting memory.
constexpr size_t kMaxSceneBytes = 64u << 20;

// "friction": {"static": mu_s, "dynamic": mu_d} of the DLO on this object.
Status ReadFriction(const Json& j, const std::string& path, world::SceneObject* obj) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"static", "dynamic"}));
  for (const char* key : {"static", "dynamic"}) {
    if (!j.contains(key)) return PathError(path + "." + key, "missing");
    Result<double> v = internal::ReadNumber(j[key], path + "." + key);
    if (!v.ok()) return v.status();
    if (*v < 0 || *v > world::kMaxFriction) {
      return PathError(path + "." + key, "must be in [0, " + std::to_string(world::kMaxFriction).substr(0, 3) + "]");
    }
    (std::string(key) == "static" ? obj->friction_static : obj->friction_dynamic) = *v;
  }
  if (obj->friction_dynamic > obj->friction_static) {
    return PathError(path + ".dynamic", "must not exceed the static coefficient");
  }
  return Status::Ok();
}

Result<world::SceneObject> ReadObject(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(
      CheckKeys(j, path, {"id", "name", "group", "box", "convex", "description", "friction"}));
  world::SceneObject obj{0, "", "", geometry::ConvexPolyhedron::MakeBox({1, 1, 1},
                                                                         geometry::Pose::Identity())
                                        .value()};
  if (!j.contains("id")) return PathError(path + ".id", "missing");
  Result<int> id = internal::ReadInt(j["id"], path + ".id");
  if (!id.ok()) return id.status();
  obj.id = *id;
  if (j.contains("name")) {
    Result<std::string> name = internal::ReadString(j["name"], path + ".name");
    if (!name.ok()) return name.status();
    obj.name = *name;
  }
  if (j.contains("group")) {
    Result<std::string> group = internal::ReadString(j["group"], path + ".group");
    if (!group.ok()) return group.status();
    if (group->empty()) return PathError(path + ".group", "must not be empty");
    obj.group = *group;
  }
  if (j.contains("description") && !j["description"].is_string()) {
    return PathError(path + ".description", "expected a string");
  }
  if (j.contains("friction")) VIREP_RETURN_IF_ERROR(ReadFriction(j["friction"], path + ".friction", &obj));
  const bool box = j.contains("box"), convex = j.contains("convex");
  if (box == convex) return PathError(path, "needs exactly one shape: \"box\" or \"convex\"");
  if (box) {
    const std::string bp = path + ".box";
    VIREP_RETURN_IF_ERROR(CheckKeys(j["box"], bp, {"size", "pose"}));
    if (!j["box"].contains("size")) return PathError(bp + ".size", "missing");
    Result<Eigen::Vector3d> size = internal::ReadVector3(j["box"]["size"], bp + ".size");
    if (!size.ok()) return size.status();
    geometry::Pose X = geometry::Pose::Identity();
    if (j["box"].contains("pose")) {
      Result<geometry::Pose> pose = internal::ReadPose(j["box"]["pose"], bp + ".pose");
      if (!pose.ok()) return pose.status();
      X = *pose;
    }
    Result<geometry::ConvexPolyhedron> shape = geometry::ConvexPolyhedron::MakeBox(*size, X);
    if (!shape.ok()) return PathError(bp, shape.status().message());
    obj.shape = *std::move(shape);
  } else {
    const std::string cp = path + ".convex";
    VIREP_RETURN_IF_ERROR(CheckKeys(j["convex"], cp, {"vertices", "pose"}));
    const Json& jv = j["convex"].contains("vertices") ? j["convex"]["vertices"] : Json();
    if (!jv.is_array()) return PathError(cp + ".vertices", "expected an array of [x, y, z]");
    if (jv.size() > 100000) return PathError(cp + ".vertices", "more than 100000 vertices");
    geometry::Pose X = geometry::Pose::Identity();
    if (j["convex"].contains("pose")) {
      Result<geometry::Pose> pose = internal::ReadPose(j["convex"]["pose"], cp + ".pose");
      if (!pose.ok()) return pose.status();
      X = *pose;
    }
    std::vector<Eigen::Vector3d> points;
    for (size_t i = 0; i < jv.size(); ++i) {
      Result<Eigen::Vector3d> p =
          internal::ReadVector3(jv[i], cp + ".vertices[" + std::to_string(i) + "]");
      if (!p.ok()) return p.status();
      points.push_back(X * *p);
    }
    Result<geometry::ConvexPolyhedron> shape = geometry::ConvexPolyhedron::MakeFromVertices(points);
    if (!shape.ok()) return PathError(cp, shape.status().message());
    obj.shape = *std::move(shape);
  }
  return obj;
}

Result<world::DloSpec> ReadDlo(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path,
                                  {"model", "length", "radius", "segments", "density",
                                   "youngs_modulus", "poisson", "grasp", "initial_gripper",
                                   "solver", "substeps", "iterations", "damping", "inextensible",
                                   "proxy"}));
  world::DloSpec d;
  if (j.contains("model")) {
    Result<std::string> m = internal::ReadString(j["model"], path + ".model");
    if (!m.ok()) return m.status();
    d.model = *m;
  }
  struct NumberField {
    const char* key;
    double* out;
  };
  for (NumberField f : {NumberField{"length", &d.length}, NumberField{"radius", &d.radius},
                        NumberField{"density", &d.density},
                        NumberField{"youngs_modulus", &d.youngs_modulus},
                        NumberField{"poisson", &d.poisson}, NumberField{"grasp", &d.grasp}}) {
    if (!j.contains(f.key)) {
      if (std::string(f.key) == "length" || std::string(f.key) == "radius") {
        return PathError(path + "." + f.key, "missing");
      }
      continue;
    }
    Result<double> v = internal::ReadNumber(j[f.key], path + "." + f.key);
    if (!v.ok()) return v.status();
    *f.out = *v;
  }
  if (!j.contains("grasp")) d.grasp = d.length;
  if (j.contains("segments")) {
    Result<int> s = internal::ReadInt(j["segments"], path + ".segments");
    if (!s.ok()) return s.status();
    d.segments = *s;
  }
  for (const char* key : {"substeps", "iterations"}) {
    if (!j.contains(key)) continue;
    Result<int> v = internal::ReadInt(j[key], path + "." + key);
    if (!v.ok()) return v.status();
    if (*v < 1) return PathError(path + "." + key, "must be >= 1");
    (std::string(key) == "substeps" ? d.substeps : d.iterations) = *v;
  }
  if (j.contains("solver")) {
    Result<std::string> v = internal::ReadString(j["solver"], path + ".solver");
    if (!v.ok()) return v.status();
    if (*v != "direct" && *v != "gauss-seidel") {
      return PathError(path + ".solver", "expected \"direct\" or \"gauss-seidel\", got \"" + v->substr(0, 40) + "\"");
    }
    d.solver = *v;
  }
  if (j.contains("damping")) {
    Result<double> v = internal::ReadNumber(j["damping"], path + ".damping");
    if (!v.ok()) return v.status();
    if (*v < 0) return PathError(path + ".damping", "must be >= 0");
    d.damping = *v;
  }
  for (const char* key : {"inextensible", "proxy"}) {
    if (!j.contains(key)) continue;
    if (!j[key].is_boolean()) return PathError(path + "." + key, "expected true or false");
    if (std::string(key) == "proxy") {
      d.proxy = j[key].get<bool>();
    } else {
      d.inextensible = j[key].get<bool>();
    }
  }
  if (j.contains("initial_gripper")) {
    Result<geometry::Pose> X = internal::ReadPose(j["initial_gripper"], path + ".initial_gripper");
    if (!X.ok()) return X.status();
    d.initial_gripper = *X;
  } else {
    return PathError(path + ".initial_gripper", "missing");
  }
  return d;
}

Result<geometry::Aabb> ReadWorkspace(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"min", "max"}));
  if (!j.contains("min") || !j.contains("max")) return PathError(path, "needs \"min\" and \"max\" ([x, y, z], m)");
  Result<Eigen::Vector3d> lo = internal::ReadVector3(j["min"], path + ".min");
  if (!lo.ok()) return lo.status();
  Result<Eigen::Vector3d> hi = internal::ReadVector3(j["max"], path + ".max");
  if (!hi.ok()) return hi.status();
  return geometry::Aabb{*lo, *hi};
}

Result<LoadedScene> ParseSceneJson(const Json& root) {
  VIREP_RETURN_IF_ERROR(
      CheckKeys(root, "$", {"format", "name", "description", "gravity", "objects", "dlo", "workspace"}));
  if (!root.contains("format")) return PathError("$.format", "missing");
  if (root["format"] != "virep-scene/1") {
    return PathError("$.format", "expected \"virep-scene/1\", got " + root["format"].dump().substr(0, 60));
  }
  std::string name;
  if (root.contains("name")) {
    Result<std::string> n = internal::ReadString(root["name"], "$.name");
    if (!n.ok()) return n.status();
    name = *n;
  }
  if (root.contains("description") && !root["description"].is_string()) {
    return PathError("$.description", "expected a string");
  }
  Eigen::Vector3d gravity(0, 0, -9.81);
  if (root.contains("gravity")) {
    Result<Eigen::Vector3d> g = internal::ReadVector3(root["gravity"], "$.gravity");
    if (!g.ok()) return g.status();
    gravity = *g;
  }
  if (!root.contains("objects") || !root["objects"].is_array()) {
    return PathError("$.objects", "expected an array of objects");
  }
  std::vector<world::SceneObject> objects;
  for (size_t i = 0; i < root["objects"].size(); ++i) {
    Result<world::SceneObject> o =
        ReadObject(root["objects"][i], "$.objects[" + std::to_string(i) + "]");
    if (!o.ok()) return o.status();
    objects.push_back(*std::move(o));
  }
  if (!root.contains("dlo")) return PathError("$.dlo", "missing");
  Result<world::DloSpec> dlo = ReadDlo(root["dlo"], "$.dlo");
  if (!dlo.ok()) return dlo.status();
  std::optional<geometry::Aabb> workspace;
  if (root.contains("workspace")) {
    Result<geometry::Aabb> w = ReadWorkspace(root["workspace"], "$.workspace");
    if (!w.ok()) return w.status();
    workspace = *w;
  }
  Result<world::Scene> scene = world::Scene::Make(name, gravity, std::move(objects), *dlo, workspace);
  if (!scene.ok()) return Status::InvalidArgument("$." + scene.status().message());
  std::string canonical = root.dump();
  std::string sha = Sha256Hex(canonical);
  return LoadedScene{*std::move(scene), std::move(sha), std::move(canonical)};
}

}  // namespace

Result<LoadedScene> ParseScene(std::string_view text, const std::string& source) {
  return internal::ParseWith<LoadedScene>(text, source, kMaxSceneBytes, ParseSceneJson);
}

Result<LoadedScene> ReadSceneFile(const std::string& path) {
  Result<std::string> text = ReadFile(path, kMaxSceneBytes);
  if (!text.ok()) return text.status();
  return ParseScene(*text, path);
}

}  // namespace virep::io
