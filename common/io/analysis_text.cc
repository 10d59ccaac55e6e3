#include "common/io/analysis_text.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace virep::io {

namespace {

[[gnu::format(printf, 2, 3)]] void Append(std::string* out, const char* fmt, ...) {
  char buf[1024];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  if (n < 0) return;
  if (static_cast<size_t>(n) < sizeof(buf)) {
    out->append(buf, static_cast<size_t>(n));
    return;
  }
  std::string big(static_cast<size_t>(n) + 1, '\0');
  va_start(args, fmt);
  std::vsnprintf(big.data(), big.size(), fmt, args);
  va_end(args);
  big.pop_back();
  *out += big;
}

std::string Vec(const Eigen::Vector3d& v, int precision = 4) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "[%.*f, %.*f, %.*f]", precision, v.x(), precision, v.y(),
                precision, v.z());
  return buf;
}

}  // namespace

std::string AnalysisToText(const teach::AnalysisResult& r) {
  std::string out;
  Append(&out, "Contact states (%ld samples; first and last index of each run, as in Table 1)\n",
              r.samples);
  Append(&out, "  %8s  %8s  %-6s  %s\n", "first", "last", "stable", "state");
  for (const auto& run : r.runs) {
    Append(&out, "  %8ld  %8ld  %-6s  %s", run.first, run.last, run.stable ? "yes" : "no", run.state.ToString().c_str());
    // A run built on undone frames or held poses says so where it is read.
    if (run.undone > 0) Append(&out, "  [%ld frames undone]", run.undone);
    if (run.rejected > 0) Append(&out, "  [%ld poses held]", run.rejected);
    Append(&out, "\n");
  }
  Append(&out, "\nTransitions (%zu)\n", r.transitions.size());
  int i = 1;
  for (const auto& t : r.transitions) {
    const std::string via = t.via ? t.via->ToString() + " -> " : "";
    Append(&out, "  %2d. %s -> %s%s  at sample %ld  [%s]%s%s\n", i++, t.from.ToString().c_str(),
                via.c_str(), t.to.ToString().c_str(), t.first, t.skill.c_str(),
                t.valid ? "" : "  INVALID", t.note.empty() ? "" : ("  (" + t.note + ")").c_str());
  }
  Append(&out, "\nProgram (%s, %zu steps)\n", program::kFormat, r.program.steps.size());
  for (const auto& s : r.program.steps) {
    if (s.skill == "TransferTo") {
      Append(&out, "  %2d  %-16s goal p=%s\n", s.index, s.skill.c_str(),
                  Vec(s.goal.translation()).c_str());
      continue;
    }
    std::string motion = s.has_direction ? "M=" + Vec(s.direction_W, 3) : "M=-";
    if (s.has_rotation) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), " rot=%.1f deg about %s", s.rotation_angle * 180.0 / M_PI,
                    Vec(s.rotation_axis_W, 2).c_str());
      motion += buf;
    }
    Append(&out, "  %2d  %-16s %s  expect %s  v=%.3f m/s  max %.3f m\n", s.index, s.skill.c_str(),
                motion.c_str(), s.to_state.c_str(), s.speed, s.max_travel);
  }
  for (const auto& w : r.warnings) Append(&out, "\nwarning: %s\n", w.c_str());
  return out;
}


}  // namespace virep::io
