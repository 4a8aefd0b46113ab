#include "contact/linear_spring_dashpot.hpp"

namespace talus {

TALUS_BLOCK_FORM(LinearSpringDashpot)

}  // namespace talus
