// Strict JSON field readers that report the JSON path of every error. Only io/*.cc include it.
#pragma once

#include <array>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/base/status.h"
#include "common/geometry/pose.h"

namespace virep::io::internal {

using Json = nlohmann::json;

/// Error "<path>: <what>".
Status PathError(const std::string& path, const std::string& what);
/// Every key of object `j` (at `path`) must be in `allowed`.
Status CheckKeys(const Json& j, const std::string& path, const std::set<std::string>& allowed);
Status RequireObject(const Json& j, const std::string& path);
Result<double> ReadNumber(const Json& j, const std::string& path);
Result<int> ReadInt(const Json& j, const std::string& path);
Result<std::string> ReadString(const Json& j, const std::string& path);
Result<Eigen::Vector3d> ReadVector3(const Json& j, const std::string& path);
/// {"p": [x, y, z], "q": [w, x, y, z]} with q optional (identity).
Result<geometry::Pose> ReadPose(const Json& j, const std::string& path);

Json PoseToJson(const geometry::Pose& X);
Json Vector3ToJson(const Eigen::Vector3d& v);

}  // namespace virep::io::internal
