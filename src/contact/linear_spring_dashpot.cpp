#include "contact/linear_spring_dashpot.hpp"

namespace talus {

TALUS_BLOCK_FORM(LinearSpringDashpot<TangentialLiggghts>)
TALUS_BLOCK_FORM(LinearSpringDashpot<TangentialCoulomb>)

}  // namespace talus
