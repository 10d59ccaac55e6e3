#include "common/contact/state.h"

#include <algorithm>
#include <charconv>
#include <tuple>

namespace virep::contact {

namespace {

auto SortKey(const ContactKey& c) {
  // Class before feature id: the order of a string never depends on what it does not show.
  return std::make_tuple(IsVertexClass(c.cls) ? 0 : 1, c.object_id, static_cast<int>(KindOf(c.cls)),
                         static_cast<int>(c.cls), c.feature, static_cast<int>(c.dlo));
}

constexpr ContactClass kAllClasses[] = {ContactClass::kVF,  ContactClass::kVE,  ContactClass::kVV,
                                        ContactClass::kEF,  ContactClass::kEE1, ContactClass::kEE2,
                                        ContactClass::kEV};

// At most this much of a bad item is quoted in an error message.
constexpr size_t kQuoteLimit = 40;

std::string Quote(std::string_view s) {
  if (s.size() <= kQuoteLimit) return "'" + std::string(s) + "'";
  return "'" + std::string(s.substr(0, kQuoteLimit)) + "...'";
}

}  // namespace

FeatureKind KindOf(ContactClass cls) {
  switch (cls) {
    case ContactClass::kVF:
    case ContactClass::kEF: return FeatureKind::kFace;
    case ContactClass::kVE:
    case ContactClass::kEE1:
    case ContactClass::kEE2: return FeatureKind::kEdge;
    case ContactClass::kVV:
    case ContactClass::kEV: return FeatureKind::kVertex;
  }
  return FeatureKind::kFace;
}

FeatureKind ContactKey::kind() const { return KindOf(cls); }

std::string ContactKey::Label() const {
  return std::string(ClassName(cls)) + "," + std::to_string(object_id);
}

bool CanonicalLess(const ContactKey& a, const ContactKey& b) { return SortKey(a) < SortKey(b); }

CompositeState::CompositeState(std::vector<ContactKey> items) : items_(std::move(items)) {
  std::sort(items_.begin(), items_.end(), CanonicalLess);
}

bool CompositeState::stable() const {
  return std::all_of(items_.begin(), items_.end(), [](const ContactKey& c) { return IsStable(c.cls); });
}

std::string RenderState(const std::vector<ContactKey>& items) {
  if (items.empty()) return "N";
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out += " & ";
    out += ClassName(items[i].cls);
    out += ',';
    out += std::to_string(items[i].object_id);
  }
  return out;
}

std::string CompositeState::ToString() const { return RenderState(items_); }

CompositeState CompositeState::WithoutFeatures() const {
  std::vector<ContactKey> v = items_;
  for (ContactKey& k : v) {
    k.feature = kUnknownFeature;
    k.dlo = IsVertexClass(k.cls) ? DloFeature::kV0 : DloFeature::kE;
  }
  return CompositeState(std::move(v));
}

Result<CompositeState> ParseState(std::string_view text) {
  if (text == "N") return CompositeState();
  if (text.empty()) return Status::InvalidArgument("empty contact state (no contact is 'N')");
  std::vector<ContactKey> items;
  size_t pos = 0;
  for (;;) {
    const size_t end = text.find(" & ", pos);
    const std::string_view item = text.substr(pos, end == std::string_view::npos ? text.npos : end - pos);
    const size_t comma = item.find(',');
    if (comma == std::string_view::npos) {
      return Status::InvalidArgument("contact " + Quote(item) + " has no ',<object id>'");
    }
    const std::string_view cls = item.substr(0, comma), id = item.substr(comma + 1);
    const auto* found = std::find_if(std::begin(kAllClasses), std::end(kAllClasses),
                                     [&](ContactClass c) { return cls == ClassName(c); });
    if (found == std::end(kAllClasses)) {
      return Status::InvalidArgument("unknown contact class " + Quote(cls) +
                                     " (V/F, V/E, V/V, E/F, E/E-1, E/E-2 or E/V)");
    }
    int object = 0;
    const auto [ptr, ec] = std::from_chars(id.data(), id.data() + id.size(), object);
    if (id.empty() || ec != std::errc() || ptr != id.data() + id.size() || object <= 0) {
      return Status::InvalidArgument("object id " + Quote(id) + " is not a positive integer");
    }
    items.push_back({*found, object, IsVertexClass(*found) ? DloFeature::kV0 : DloFeature::kE,
                     kUnknownFeature});
    if (end == std::string_view::npos) break;
    pos = end + 3;
  }
  return CompositeState(std::move(items));
}

}  // namespace virep::contact
