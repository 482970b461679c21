#pragma once
// A plan response as one line for test failure messages: its status, the field and message of an
// invalid request, Ipopt's status, and the solve ladder's attempts.
#include <string>

#include "core/planner/plan_types.h"

namespace drcmpc::test {

inline std::string describe(const PlanResponse& r) {
  std::string s = std::string(toString(r.status));
  if (!r.field.empty()) s += " [" + r.field + "]";
  if (!r.message.empty()) s += " (" + r.message + ")";
  if (!r.solver_status.empty()) s += " solver: " + r.solver_status;
  if (!r.attempts.empty()) {
    s += "; attempts:";
    for (const PlanAttempt& a : r.attempts)
      s += " [" + a.kind + ": " + a.status + ", " + std::to_string(a.iterations) + " it]";
  }
  return s;
}

}  // namespace drcmpc::test
