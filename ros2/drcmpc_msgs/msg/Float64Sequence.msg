# One row of a per-obstacle table (PlanResponse's risk, epsilon_effective, dr_support_margin,
# saturation_radius, distance_to_distributions).
float64[] values
