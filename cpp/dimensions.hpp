// The largest sizes of a compiled step: every fixed array of the typed
// structs (step_types.hpp and the concepts' headers) is this long, so that a
// step allocates nothing.
#pragma once

namespace hic::step {

// Largest number of joint velocities (and, doubled, of configuration entries).
inline constexpr int NV_MAX = 32;
inline constexpr int NQ_MAX = 2 * NV_MAX;
inline constexpr int M_MAX = 6;  // task dimension
inline constexpr int K_MAX = 3;  // force dimension

}  // namespace hic::step
