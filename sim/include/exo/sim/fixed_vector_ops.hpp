// Fixed-length kernels for SUNDIALS' serial N_Vector. CVODE spends ~25 % of a sim tick in the
// generic serial kernels (linear sums, fused Nordsieck updates, weighted RMS norms) on vectors of
// length 4, where each call's loop setup and aliasing checks cost more than the arithmetic.
// These replace the hottest entries of a serial vector's ops table with loops of compile-time
// length. The data layout stays the serial one (NV_DATA_S), so every other op, N_VClone
// (which copies the ops) and the user's NV_DATA_S access keep working unchanged.
#pragma once

#include <nvector/nvector_serial.h>

namespace exo::sim {

// Installs the kernels on `v` (a serial vector) when its length is `kFixedVectorLength`; returns
// whether it did. Call on the template vector before CVodeInit, so CVODE's clones inherit them.
inline constexpr sunindextype kFixedVectorLength = 4;
bool install_fixed_vector_ops(N_Vector v) noexcept;

}  // namespace exo::sim
