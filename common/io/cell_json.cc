#include "common/io/cell_json.h"

#include <cmath>

#include "common/io/internal/json_util.h"

namespace virep::io {

namespace {

using internal::Json;
using internal::PathError;

Result<double> Positive(const Json& j, const std::string& key, double max) {
  Result<double> v = internal::ReadNumber(j[key], "$." + key);
  if (!v.ok()) return v.status();
  if (!(*v > 0) || *v > max) return PathError("$." + key, "must be in (0, " + std::to_string(max).substr(0, 6) + "]");
  return *v;
}

Result<program::CellLimits> ReadCell(const Json& root) {
  VIREP_RETURN_IF_ERROR(internal::RequireObject(root, "$"));
  VIREP_RETURN_IF_ERROR(internal::CheckKeys(root, "$", {"format", "name", "description", "workspace", "base", "reach",
                                                        "max_speed_contact", "max_speed_free", "max_travel"}));
  Result<std::string> format = internal::ReadString(root.contains("format") ? root["format"] : Json(), "$.format");
  if (!format.ok()) return format.status();
  if (*format != "virep-cell/1") return PathError("$.format", "expected \"virep-cell/1\"");
  program::CellLimits c;
  if (root.contains("name")) {
    Result<std::string> name = internal::ReadString(root["name"], "$.name");
    if (!name.ok()) return name.status();
    c.name = "cell \"" + *name + "\"";
  } else {
    c.name = "the cell";
  }
  if (!root.contains("workspace")) return PathError("$.workspace", "missing");
  const Json& w = root["workspace"];
  VIREP_RETURN_IF_ERROR(internal::RequireObject(w, "$.workspace"));
  VIREP_RETURN_IF_ERROR(internal::CheckKeys(w, "$.workspace", {"min", "max"}));
  Result<Eigen::Vector3d> lo = internal::ReadVector3(w.contains("min") ? w["min"] : Json(), "$.workspace.min");
  if (!lo.ok()) return lo.status();
  Result<Eigen::Vector3d> hi = internal::ReadVector3(w.contains("max") ? w["max"] : Json(), "$.workspace.max");
  if (!hi.ok()) return hi.status();
  if (!(lo->array() < hi->array()).all() || lo->cwiseAbs().maxCoeff() > 1000 || hi->cwiseAbs().maxCoeff() > 1000) {
    return PathError("$.workspace", "min must be below max on every axis, within 1000 m");
  }
  c.workspace = {*lo, *hi};
  if (root.contains("base")) {
    Result<Eigen::Vector3d> b = internal::ReadVector3(root["base"], "$.base");
    if (!b.ok()) return b.status();
    c.base = *b;
    if (!root.contains("reach")) return PathError("$.reach", "required with a base");
  }
  if (root.contains("reach")) {
    if (!c.base) return PathError("$.reach", "needs a base");
    Result<double> r = Positive(root, "reach", 100.0);
    if (!r.ok()) return r.status();
    c.reach = *r;
  }
  for (auto [key, out, max] : {std::tuple{"max_speed_contact", &c.max_speed_contact, 1.0},
                               std::tuple{"max_speed_free", &c.max_speed_free, 10.0},
                               std::tuple{"max_travel", &c.max_travel, 10.0}}) {
    if (!root.contains(key)) continue;
    Result<double> v = Positive(root, key, max);
    if (!v.ok()) return v.status();
    *out = *v;
  }
  return c;
}

}  // namespace

Result<program::CellLimits> CellFromJson(std::string_view text, const std::string& source) {
  return internal::ParseWith<program::CellLimits>(text, source, 1 << 20, ReadCell);
}

}  // namespace virep::io
