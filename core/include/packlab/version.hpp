// The packlab version, for provenance.
#pragma once

namespace packlab {
const char* version();
}
