#include "servosim/math/check.hpp"

#include <sstream>
#include <stdexcept>

namespace servosim {

void throw_invalid(std::string_view who, std::string_view what) {
  throw std::invalid_argument(std::string(who) + ": " + std::string(what));
}

void throw_invalid(std::string_view who, std::string_view what, double value) {
  std::ostringstream os;
  os.precision(17);
  os << who << ": " << what << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

}  // namespace servosim
