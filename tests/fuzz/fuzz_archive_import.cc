// Fuzzes the archive import path: any bytes given as a demonstration CSV are either refused
// with nothing stored (all or nothing), or stored so that exporting them reads back to the very
// same samples (and the archive stays sound).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "storage/archive.h"
#include "storage/sqlite/sqlite_store.h"

namespace {
// A small scene: one box under the RLO, picked up where demonstrations usually start.
constexpr const char* kScene = R"({"format": "virep-scene/1", "name": "fuzz",
  "objects": [{"id": 1, "box": {"size": [0.4, 0.4, 0.1], "pose": {"p": [0.5, 0, -0.05]}}}],
  "dlo": {"model": "rigid", "length": 0.2, "radius": 0.004, "initial_gripper": {"p": [0.52, 0, 0.0537]}}})";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace virep;
  static const io::LoadedScene scene = io::ParseScene(kScene, "fuzz-scene").value();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto store = storage::OpenSqliteStore(":memory:").value();
  auto demo = io::ParseDemoCsv(text, "fuzz.csv");
  if (!demo.ok()) return 0;
  auto imported = storage::ImportDemonstration(*store, scene, *demo, storage::ImportOptions{}, {}, {});
  const auto listed = store->ListDemonstrations({}).value();
  if (!imported.ok()) {
    if (!listed.empty()) __builtin_trap();  // A refused import left rows behind.
    return 0;
  }
  if (listed.size() != 1) __builtin_trap();
  auto csv = storage::ExportCsv(*store, imported->demonstration_id);
  if (!csv.ok()) __builtin_trap();
  auto back = io::ParseDemoCsv(*csv, "export.csv");
  if (!back.ok() || back->samples.size() != demo->samples.size()) __builtin_trap();
  for (size_t i = 0; i < back->samples.size(); ++i) {
    if (back->samples[i].t != demo->samples[i].t) __builtin_trap();
    if (back->samples[i].X_WD.translation() != demo->samples[i].X_WD.translation()) __builtin_trap();
    if (back->samples[i].grip != demo->samples[i].grip) __builtin_trap();
  }
  if (!store->CheckIntegrity().ok()) __builtin_trap();
  return 0;
}
