// Which contact-force loop the engine runs: the portable scalar loop or a vector one (AVX2, AVX-512),
// picked at run time for the CPU, so one portable binary uses the best the machine has.
// The vector loops give bit-identical results to the scalar one (core/src/simd_forces.hpp).
#pragma once

namespace packlab {

enum class ForceKernel { scalar, avx2, avx512 };

// "scalar", "avx2" or "avx512".
const char* force_kernel_name(ForceKernel kernel);

// The fastest kernel this CPU runs, unless the environment variable PACKLAB_KERNEL names one
// (scalar, avx2, avx512; "auto" or empty = the fastest). Throws UserError for an unknown name or a
// kernel the CPU cannot run. Read at every call, so a test can switch it between engines.
ForceKernel selected_force_kernel();

}  // namespace packlab
