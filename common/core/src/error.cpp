#include "pitsense/core/result.hpp"

namespace pitsense {

std::string Error::to_string() const {
  std::string s;
  if (!where.empty()) s += where + ": ";
  s += message;
  if (!code.empty()) s += " [" + code + "]";
  return s;
}

}  // namespace pitsense
