# One row of a per-obstacle table (PlanResponse's risk, epsilon_effective, dr_support_margin).
float64[] values
