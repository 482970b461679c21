#include "core/sim/behavior.h"

#include <stdexcept>

namespace drcmpc {

const char* toString(ObstacleBehavior b) {
  switch (b) {
    case ObstacleBehavior::Neutral:
      return "neutral";
    case ObstacleBehavior::Cooperative:
      return "cooperative";
    case ObstacleBehavior::Adversarial:
      return "adversarial";
    case ObstacleBehavior::ConstantVelocity:
      return "constant_velocity";
  }
  return "unknown";
}

ObstacleBehavior obstacleBehaviorFromName(const std::string& name) {
  for (ObstacleBehavior b : {ObstacleBehavior::Neutral, ObstacleBehavior::Cooperative,
                             ObstacleBehavior::Adversarial, ObstacleBehavior::ConstantVelocity})
    if (name == toString(b)) return b;
  throw std::invalid_argument("unknown obstacle behaviour '" + name +
                              "' (known: neutral, cooperative, adversarial, constant_velocity)");
}

}  // namespace drcmpc
