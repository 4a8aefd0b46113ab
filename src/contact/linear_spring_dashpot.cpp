#include "contact/linear_spring_dashpot.hpp"

namespace talus {

TALUS_BLOCK_FORMS_ROLLING(LinearSpringDashpot, TangentialLiggghts)
TALUS_BLOCK_FORMS_ROLLING(LinearSpringDashpot, TangentialCoulomb)

}  // namespace talus
