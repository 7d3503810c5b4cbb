#include "core/common/text.hpp"

#include <iomanip>
#include <sstream>

namespace drawerbench {

std::string fixed(double value, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << value;
  return s.str();
}

}  // namespace drawerbench
