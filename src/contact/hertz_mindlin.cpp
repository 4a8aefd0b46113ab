#include "contact/hertz_mindlin.hpp"

namespace talus {

TALUS_BLOCK_FORM(HertzMindlin)

}  // namespace talus
