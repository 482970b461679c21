# The bicycle model's input.
float64 a      # [m/s^2] acceleration
float64 delta  # [rad] steering angle
