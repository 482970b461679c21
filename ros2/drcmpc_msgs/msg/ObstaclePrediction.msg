# One obstacle's predicted positions p_obs(1..N).
string id
string predictor   # constant_velocity | ckme
Point[] predicted
