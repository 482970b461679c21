# A predicted obstacle position.
float64 x  # [m]
float64 y  # [m]
