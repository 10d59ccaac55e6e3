// Fuzzes the demonstration CSV reader: any input gives samples or an error naming a line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/io/demo_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto demo = virep::io::ParseDemoCsv(text, "fuzz.csv");
  if (demo.ok()) {
    // What the reader accepts must satisfy the format's invariants.
    for (size_t i = 0; i < demo->samples.size(); ++i) {
      const auto& s = demo->samples[i];
      if (!std::isfinite(s.t) || !s.X_WD.matrix().allFinite()) __builtin_trap();
      if (i > 0 && !(s.t > demo->samples[i - 1].t)) __builtin_trap();
    }
  }
  return 0;
}
