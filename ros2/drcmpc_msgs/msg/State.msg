# The bicycle model's state (SI units).
float64 px     # [m]
float64 py     # [m]
float64 theta  # [rad]
float64 v      # [m/s]
