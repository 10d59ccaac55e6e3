// Scene files, format "virep-scene/1" (`architecture.md` §4.1).
#pragma once

#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/io/file.h"
#include "common/world/scene.h"

namespace virep::io {

struct LoadedScene {
  world::Scene scene;
  std::string sha256;  ///< Of the canonical JSON (key-sorted, no whitespace): content address.
  std::string canonical_json;  ///< The document as hashed; ParseScene() reads it back.
};

/// Parses a scene document. Unknown keys and bad values are errors naming the JSON path
/// (`$.objects[2].box.size[1]: number is not finite`), prefixed with `source`.
Result<LoadedScene> ParseScene(std::string_view text, const std::string& source);

/// Reads and parses a scene file; errors are prefixed with the path.
Result<LoadedScene> ReadSceneFile(const std::string& path);


/// The scene as the 3D view draws it ("scene" of virep-review/1 and virep-live/1): objects
/// with their hull vertices (world, rounded to 0.01 mm) and faces, groups, workspace, DLO.
std::string SceneViewToJson(const world::Scene& scene, const std::string& sha256);

}  // namespace virep::io
