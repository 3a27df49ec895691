// Number formatting shared by the CAS's reason texts (private to cas/src).
#pragma once

#include <sstream>
#include <string>

namespace auvsil::cas::detail {

// Three significant digits, as every reason text has them.
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace auvsil::cas::detail
