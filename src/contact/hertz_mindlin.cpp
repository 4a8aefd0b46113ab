#include "contact/hertz_mindlin.hpp"

namespace talus {

TALUS_BLOCK_FORM(HertzMindlin<TangentialLiggghts>)
TALUS_BLOCK_FORM(HertzMindlin<TangentialCoulomb>)

}  // namespace talus
