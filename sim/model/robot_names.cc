#include "sim/model/robot_names.h"

namespace ortamp {

std::string armJointName(int i) { return "panda_joint" + std::to_string(i + 1); }
std::string armLinkName(int i) { return "panda_link" + std::to_string(i); }
std::string objectBodyName(int i) { return "object_" + std::to_string(i); }

}  // namespace ortamp
