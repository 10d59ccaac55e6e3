#include "common/io/demo_csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/base/sha256.h"
#include "common/io/file.h"

namespace virep::io {

namespace {

// Demonstrations are an hour at 1 kHz at most in practice (~300 MB); refuse beyond 1 GiB.
constexpr size_t kMaxDemoBytes = 1u << 30;

// Splits a CSV line; fields may be quoted (RFC 4180: "a,b" and "" for a quote), as exported
// state strings are. Returns false on an unterminated quote.
bool Split(std::string_view line, std::vector<std::string>* out) {
  out->clear();
  if (line.find('"') == std::string_view::npos) {
    size_t start = 0;
    for (;;) {
      const size_t comma = line.find(',', start);
      out->emplace_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                           : comma - start));
      if (comma == std::string_view::npos) return true;
      start = comma + 1;
    }
  }
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out->push_back(std::move(field));
      field.clear();
    } else {
      field += c;
    }
  }
  out->push_back(std::move(field));
  return !quoted;
}

// A value quoted in an error message: at most 40 bytes (a 10 MB field is not echoed).
std::string Excerpt(std::string_view s) {
  constexpr size_t kMax = 40;
  return s.size() <= kMax ? std::string(s) : std::string(s.substr(0, kMax)) + "... (" + std::to_string(s.size()) + " bytes)";
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool ParseDouble(std::string_view s, double* out) {
  s = Trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

Result<teach::Demonstration> ParseDemoCsv(std::string_view text, const std::string& source) {
  if (text.size() > kMaxDemoBytes) return Status::InvalidArgument(source + ": file too large");
  if (text.find('\0') != std::string_view::npos) {
    return Status::InvalidArgument(source + ": binary data (NUL byte) in a CSV file");
  }
  // A UTF-8 byte order mark (spreadsheet exports) is accepted, as the JSON reader does.
  const std::string_view bytes = text;  // Hashed as given.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  teach::Demonstration demo;
  demo.name = source;
  static const char* kColumns[] = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  int grip_column = -1;
  size_t num_columns = 0;
  bool have_header = false;
  long line_number = 0;
  size_t pos = 0;
  std::vector<std::string> fields;
  auto error = [&](const std::string& what) {
    return Status::InvalidArgument(source + ":" + std::to_string(line_number) + ": " + what);
  };
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = Trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    if (!Split(line, &fields)) return error("unterminated quoted field");
    if (!have_header) {
      if (fields.size() < 8) return error("header must start with t,x,y,z,qw,qx,qy,qz");
      for (size_t i = 0; i < 8; ++i) {
        if (Trim(fields[i]) != kColumns[i]) {
          return error("header column " + std::to_string(i + 1) + " must be \"" + kColumns[i] +
                       "\", got \"" + Excerpt(Trim(fields[i])) + "\"");
        }
      }
      for (size_t i = 8; i < fields.size(); ++i) {
        if (Trim(fields[i]) == "grip") grip_column = static_cast<int>(i);
      }
      num_columns = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != num_columns) {
      return error("expected " + std::to_string(num_columns) + " fields, got " +
                   std::to_string(fields.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      if (!ParseDouble(fields[i], &v[i])) {
        return error("column " + std::string(kColumns[i]) + ": not a number: \"" +
                     Excerpt(Trim(fields[i])) + "\"");
      }
      if (!std::isfinite(v[i])) return error("column " + std::string(kColumns[i]) + " is not finite");
    }
    teach::DemoSample s;
    s.t = v[0];
    if (!demo.samples.empty() && !(s.t > demo.samples.back().t)) {
      return error("t must increase strictly (previous " + std::to_string(demo.samples.back().t) +
                   ", got " + std::to_string(s.t) + ")");
    }
    Result<geometry::Pose> X = geometry::PoseFromPositionQuaternion({v[1], v[2], v[3]},
                                                                    {v[4], v[5], v[6], v[7]});
    if (!X.ok()) return error(X.status().message());
    s.X_WD = *X;
    if (grip_column >= 0) {
      const std::string_view g = Trim(fields[grip_column]);
      if (g == "1") {
        s.grip = true;
      } else if (g == "0") {
        s.grip = false;
      } else {
        return error("column grip must be 0 or 1, got \"" + Excerpt(g) + "\"");
      }
    }
    demo.samples.push_back(s);
    demo.lines.push_back(line_number);
  }
  if (!have_header) return Status::InvalidArgument(source + ": empty file (no header)");
  if (demo.samples.empty()) return Status::InvalidArgument(source + ": no samples after the header");
  demo.sha256 = Sha256Hex(bytes);
  return demo;
}

Result<teach::Demonstration> ReadDemoFile(const std::string& path) {
  Result<std::string> text = ReadFile(path, kMaxDemoBytes);
  if (!text.ok()) return text.status();
  return ParseDemoCsv(*text, path);
}

void AppendCsvNumber(std::string* out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, ec == std::errc() ? end : buf);
}

std::string WriteDemoCsv(const teach::Demonstration& demo) {
  std::string out = "t,x,y,z,qw,qx,qy,qz,grip\n";
  out.reserve(out.size() + demo.samples.size() * 96);
  for (const auto& s : demo.samples) {
    const auto q = geometry::QuaternionWxyz(s.X_WD);
    const Eigen::Vector3d& p = s.X_WD.translation();
    for (const double v : {s.t, p.x(), p.y(), p.z(), q[0], q[1], q[2], q[3]}) {
      AppendCsvNumber(&out, v);
      out += ',';
    }
    out += s.grip ? "1\n" : "0\n";
  }
  return out;
}

}  // namespace virep::io
