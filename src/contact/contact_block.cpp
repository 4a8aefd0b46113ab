#include "contact/contact_block.hpp"

#include "core/simd.hpp"

namespace talus {

bool block_kernel_pays() { return cpu_has_avx512(); }

}  // namespace talus
