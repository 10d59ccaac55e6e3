#include "common/contact/contact.h"

namespace virep::contact {

const char* ClassName(ContactClass cls) {
  switch (cls) {
    case ContactClass::kVF: return "V/F";
    case ContactClass::kVE: return "V/E";
    case ContactClass::kVV: return "V/V";
    case ContactClass::kEF: return "E/F";
    case ContactClass::kEE1: return "E/E-1";
    case ContactClass::kEE2: return "E/E-2";
    case ContactClass::kEV: return "E/V";
  }
  return "?";
}

bool IsStable(ContactClass cls) {
  return cls == ContactClass::kVF || cls == ContactClass::kEF || cls == ContactClass::kEE2;
}

std::string SingleContact::Label() const {
  return std::string(ClassName(cls)) + "," + std::to_string(object_id);
}

}  // namespace virep::contact
