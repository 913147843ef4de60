// Runtime choice of the force kernel (packlab/force_kernel.hpp).
#include "packlab/force_kernel.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <string>

#include "packlab/error.hpp"

namespace packlab {

namespace {
bool cpu_has(ForceKernel kernel) {
    switch (kernel) {
        case ForceKernel::scalar: return true;
        case ForceKernel::avx2: return __builtin_cpu_supports("avx2");
        case ForceKernel::avx512: return __builtin_cpu_supports("avx512f");
    }
    return false;
}
}  // namespace

const char* force_kernel_name(ForceKernel kernel) {
    switch (kernel) {
        case ForceKernel::scalar: return "scalar";
        case ForceKernel::avx2: return "avx2";
        case ForceKernel::avx512: return "avx512";
    }
    return "?";
}

ForceKernel selected_force_kernel() {
    const char* env = std::getenv("PACKLAB_KERNEL");
    const std::string want = env ? env : "";
    if (want.empty() || want == "auto") {
        for (ForceKernel k : {ForceKernel::avx512, ForceKernel::avx2})
            if (cpu_has(k)) return k;
        return ForceKernel::scalar;
    }
    for (ForceKernel k : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
        if (want != force_kernel_name(k)) continue;
        if (!cpu_has(k))
            throw UserError(fmt::format("PACKLAB_KERNEL={}: this CPU cannot run the {} force kernel; use "
                                        "scalar{}, or unset PACKLAB_KERNEL for the fastest it has",
                                        want, want, cpu_has(ForceKernel::avx2) ? " or avx2" : ""));
        return k;
    }
    throw UserError(fmt::format("PACKLAB_KERNEL={}: unknown force kernel; use scalar, avx2, avx512 or auto", want));
}

}  // namespace packlab
