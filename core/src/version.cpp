// The packlab version, compiled in from the project version.
#include "packlab/version.hpp"

namespace packlab {
const char* version() { return PACKLAB_VERSION; }
}  // namespace packlab
