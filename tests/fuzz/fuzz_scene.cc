// Fuzzes the scene reader: any input gives a scene or an error, never a crash or a hang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/io/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto scene = virep::io::ParseScene(text, "fuzz.json");
  if (!scene.ok() && scene.status().message().empty()) __builtin_trap();
  return 0;
}
