#include "contact/hertz_mindlin.hpp"

namespace talus {

TALUS_BLOCK_FORMS_ROLLING(HertzMindlin, TangentialLiggghts)
TALUS_BLOCK_FORMS_ROLLING(HertzMindlin, TangentialCoulomb)

}  // namespace talus
