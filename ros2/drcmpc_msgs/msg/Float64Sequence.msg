# One row of a per-obstacle table (PlanResponse's risk and epsilon_effective).
float64[] values
