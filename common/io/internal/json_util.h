// Strict JSON field readers that report the JSON path of every error. Only io/*.cc include it.
#pragma once

#include <array>
#include <set>
#include <string>
#include <string_view>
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

/// Parses `text` (at most `max_bytes`) and reads the document with `read` (const Json& ->
/// Result<T>). Every error names `source`; a JSON library exception from `read` (a type it did
/// not anticipate) becomes a clear error, never a crash.
template <typename T, typename Read>
Result<T> ParseWith(std::string_view text, const std::string& source, size_t max_bytes, Read&& read) {
  if (text.size() > max_bytes) {
    return Status::InvalidArgument(source + ": larger than " + std::to_string(max_bytes >> 20) + " MiB");
  }
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {
    return Status::InvalidArgument(source + ": malformed JSON: " + std::string(e.what()).substr(0, 300));
  }
  try {
    Result<T> out = read(root);
    if (!out.ok()) return out.status().WithContext(source);
    return out;
  } catch (const Json::exception& e) {
    return Status::InvalidArgument(source + ": " + std::string(e.what()).substr(0, 300));
  }
}

Json PoseToJson(const geometry::Pose& X);
Json Vector3ToJson(const Eigen::Vector3d& v);

}  // namespace virep::io::internal

namespace virep::teach {
struct AnalysisResult;
}

namespace virep::io::internal {
/// The "virep-analysis/1" object (analysis_json.cc), for documents that contain one.
Json AnalysisJson(const teach::AnalysisResult& r, bool per_sample);
}  // namespace virep::io::internal
