#include "common/io/internal/json_util.h"

#include <cmath>
#include <limits>

namespace virep::io::internal {

Status PathError(const std::string& path, const std::string& what) {
  return Status::InvalidArgument(path + ": " + what);
}

Status RequireObject(const Json& j, const std::string& path) {
  if (!j.is_object()) return PathError(path, "expected an object");
  return Status::Ok();
}

Status CheckKeys(const Json& j, const std::string& path, const std::set<std::string>& allowed) {
  VIREP_RETURN_IF_ERROR(RequireObject(j, path));
  for (const auto& item : j.items()) {
    if (!allowed.count(item.key())) return PathError(path + "." + item.key(), "unknown key");
  }
  return Status::Ok();
}

Result<double> ReadNumber(const Json& j, const std::string& path) {
  if (!j.is_number()) return PathError(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) return PathError(path, "number is not finite");
  return v;
}

Result<int> ReadInt(const Json& j, const std::string& path) {
  if (!j.is_number_integer()) return PathError(path, "expected an integer");
  const auto v = j.get<long long>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return PathError(path, "integer out of range");
  }
  return static_cast<int>(v);
}

Result<std::string> ReadString(const Json& j, const std::string& path) {
  if (!j.is_string()) return PathError(path, "expected a string");
  return j.get<std::string>();
}

Result<Eigen::Vector3d> ReadVector3(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) return PathError(path, "expected an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    Result<double> x = ReadNumber(j[i], path + "[" + std::to_string(i) + "]");
    if (!x.ok()) return x.status();
    v[i] = *x;
  }
  return v;
}

Result<geometry::Pose> ReadPose(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"p", "q"}));
  if (!j.contains("p")) return PathError(path + ".p", "missing");
  Result<Eigen::Vector3d> p = ReadVector3(j["p"], path + ".p");
  if (!p.ok()) return p.status();
  std::array<double, 4> q = {1, 0, 0, 0};
  if (j.contains("q")) {
    const Json& jq = j["q"];
    if (!jq.is_array() || jq.size() != 4) return PathError(path + ".q", "expected [w, x, y, z]");
    for (int i = 0; i < 4; ++i) {
      Result<double> c = ReadNumber(jq[i], path + ".q[" + std::to_string(i) + "]");
      if (!c.ok()) return c.status();
      q[i] = *c;
    }
  }
  Result<geometry::Pose> pose = geometry::PoseFromPositionQuaternion(*p, q);
  if (!pose.ok()) return PathError(path, pose.status().message());
  return pose;
}

Json Vector3ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json PoseToJson(const geometry::Pose& X) {
  const auto q = geometry::QuaternionWxyz(X);
  return Json{{"p", Vector3ToJson(X.translation())}, {"q", Json::array({q[0], q[1], q[2], q[3]})}};
}

}  // namespace virep::io::internal
