#include "common/io/demo_csv.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "common/base/sha256.h"
#include "common/io/file.h"

namespace virep::io {

namespace {

// Demonstrations are an hour at 1 kHz at most in practice (~300 MB); refuse beyond 1 GiB.
constexpr size_t kMaxDemoBytes = 1u << 30;
// A sample line is about 100 bytes; exported rows with a state string a few hundred.
constexpr size_t kMaxLineBytes = 64u << 10;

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

// The rules of the format, one line at a time (ParseDemoCsv and DemoCsvReader share them).
class DemoLineParser {
 public:
  explicit DemoLineParser(std::string source) : source_(std::move(source)) {}

  /// Takes line `++line_number`; sets *is_sample and *sample for a sample line.
  Status Line(std::string_view raw, teach::DemoSample* sample, bool* is_sample) {
    *is_sample = false;
    ++line_number_;
    if (line_number_ == 1 && raw.substr(0, 3) == "\xEF\xBB\xBF") raw.remove_prefix(3);  // UTF-8 BOM
    if (raw.find('\0') != std::string_view::npos) return Error("binary data (NUL byte) in a CSV file");
    const std::string_view line = Trim(raw);
    if (line.empty() || line.front() == '#') return Status::Ok();
    if (!Split(line, &fields_)) return Error("unterminated quoted field");
    if (!have_header_) return Header();
    if (fields_.size() != num_columns_) {
      return Error("expected " + std::to_string(num_columns_) + " fields, got " + std::to_string(fields_.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      if (!ParseDouble(fields_[i], &v[i])) {
        return Error("column " + std::string(kColumns[i]) + ": not a number: \"" + Excerpt(Trim(fields_[i])) + "\"");
      }
      if (!std::isfinite(v[i])) return Error("column " + std::string(kColumns[i]) + " is not finite");
    }
    if (samples_ > 0 && !(v[0] > last_t_)) {
      return Error("t must increase strictly (previous " + std::to_string(last_t_) + ", got " + std::to_string(v[0]) + ")");
    }
    Result<geometry::Pose> X = geometry::PoseFromPositionQuaternion({v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]});
    if (!X.ok()) return Error(X.status().message());
    sample->t = v[0];
    sample->X_WD = *X;
    sample->grip = true;
    if (grip_column_ >= 0) {
      const std::string_view g = Trim(fields_[grip_column_]);
      if (g != "0" && g != "1") return Error("column grip must be 0 or 1, got \"" + Excerpt(g) + "\"");
      sample->grip = g == "1";
    }
    last_t_ = v[0];
    ++samples_;
    *is_sample = true;
    return Status::Ok();
  }

  /// After the last line: a header and at least one sample were there.
  Status End() const {
    if (!have_header_) return Status::InvalidArgument(source_ + ": empty file (no header)");
    if (samples_ == 0) return Status::InvalidArgument(source_ + ": no samples after the header");
    return Status::Ok();
  }
  long line_number() const { return line_number_; }

 private:
  static constexpr const char* kColumns[] = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};

  Status Error(const std::string& what) const {
    return Status::InvalidArgument(source_ + ":" + std::to_string(line_number_) + ": " + what);
  }

  Status Header() {
    if (fields_.size() < 8) return Error("header must start with t,x,y,z,qw,qx,qy,qz");
    for (size_t i = 0; i < 8; ++i) {
      if (Trim(fields_[i]) != kColumns[i]) {
        return Error("header column " + std::to_string(i + 1) + " must be \"" + kColumns[i] + "\", got \"" +
                     Excerpt(Trim(fields_[i])) + "\"");
      }
    }
    for (size_t i = 8; i < fields_.size(); ++i) {
      if (Trim(fields_[i]) == "grip") grip_column_ = static_cast<int>(i);
    }
    num_columns_ = fields_.size();
    have_header_ = true;
    return Status::Ok();
  }

  std::string source_;
  std::vector<std::string> fields_;
  int grip_column_{-1};
  size_t num_columns_{0};
  bool have_header_{false};
  long line_number_{0};
  long samples_{0};
  double last_t_{0.0};
};

}  // namespace

Result<teach::Demonstration> ParseDemoCsv(std::string_view text, const std::string& source) {
  if (text.size() > kMaxDemoBytes) return Status::InvalidArgument(source + ": file too large");
  teach::Demonstration demo;
  demo.name = source;
  DemoLineParser parser(source);
  teach::DemoSample sample;
  bool is_sample = false;
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    VIREP_RETURN_IF_ERROR(parser.Line(text.substr(pos, end - pos), &sample, &is_sample));
    pos = end + 1;
    if (!is_sample) continue;
    demo.samples.push_back(sample);
    demo.lines.push_back(parser.line_number());
  }
  VIREP_RETURN_IF_ERROR(parser.End());
  demo.sha256 = Sha256Hex(text);
  return demo;
}

struct DemoCsvReader::Impl {
  std::unique_ptr<FILE, int (*)(FILE*)> file{nullptr, &std::fclose};
  std::string path;
  std::optional<DemoLineParser> parser;
  Sha256 sha;
  std::string line;
  size_t bytes{0};
  long sample_line{0};
  bool done{false};
};

DemoCsvReader::DemoCsvReader() : impl_(new Impl) {}
DemoCsvReader::~DemoCsvReader() = default;

Result<std::unique_ptr<DemoCsvReader>> DemoCsvReader::Open(const std::string& path) {
  std::unique_ptr<DemoCsvReader> r(new DemoCsvReader);
  errno = 0;
  r->impl_->file.reset(std::fopen(path.c_str(), "rb"));
  if (!r->impl_->file) {
    if (errno == ENOENT) return Status::NotFound(path + ": no such file");
    return Status::InvalidArgument(path + ": cannot open: " + std::strerror(errno));
  }
  r->impl_->path = path;
  VIREP_RETURN_IF_ERROR(r->Rewind());
  return r;
}

Status DemoCsvReader::Rewind() {
  Impl& m = *impl_;
  if (std::fseek(m.file.get(), 0, SEEK_SET) != 0) return Status::InvalidArgument(m.path + ": cannot be read twice (not a file)");
  m.parser.emplace(m.path);
  m.sha = Sha256();
  m.bytes = 0;
  m.done = false;
  return Status::Ok();
}

Result<bool> DemoCsvReader::Next(teach::DemoSample* sample) {
  Impl& m = *impl_;
  while (!m.done) {
    m.line.clear();
    int c;
    while ((c = std::fgetc(m.file.get())) != EOF && c != '\n') {
      if (m.line.size() >= kMaxLineBytes) {
        return Status::InvalidArgument(m.path + ":" + std::to_string(m.parser->line_number() + 1) +
                                       ": a line longer than " + std::to_string(kMaxLineBytes >> 10) + " KiB");
      }
      m.line += static_cast<char>(c);
    }
    if (c == EOF) {
      if (std::ferror(m.file.get())) {
        if (errno == EISDIR) return Status::InvalidArgument(m.path + ": is a directory");
        return Status::IoError(m.path + ": read error: " + std::strerror(errno));
      }
      m.done = true;
      if (m.line.empty()) break;
    }
    m.bytes += m.line.size() + (c == '\n');
    if (m.bytes > kMaxDemoBytes) return Status::InvalidArgument(m.path + ": file too large");
    m.sha.Update(m.line);
    if (c == '\n') m.sha.Update("\n");
    bool is_sample = false;
    VIREP_RETURN_IF_ERROR(m.parser->Line(m.line, sample, &is_sample));
    if (is_sample) {
      m.sample_line = m.parser->line_number();
      return true;
    }
  }
  VIREP_RETURN_IF_ERROR(m.parser->End());
  return false;
}

long DemoCsvReader::line() const { return impl_->sample_line; }
std::string DemoCsvReader::sha256() const { return impl_->sha.HexDigest(); }
const std::string& DemoCsvReader::name() const { return impl_->path; }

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
