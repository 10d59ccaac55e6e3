// Fuzzes the program IR reader: any bytes give a program that passes ValidateProgram and
// writes back to JSON the reader takes again, or an error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/io/analysis_json.h"
#include "common/io/program_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto p = virep::io::ProgramFromJson(text, "fuzz.json");
  if (p.ok()) {
    if (!virep::program::ValidateProgram(*p).ok()) __builtin_trap();
    if (!virep::io::ProgramFromJson(virep::io::ProgramToJson(*p), "again.json").ok()) __builtin_trap();
  }
  return 0;
}
