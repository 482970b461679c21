# Topic /drcmpc/plan_request: one planning request (the JSON request of docs/api.md). Optional
# numbers travel as a has_X flag and a value.
string client_id   # the requester: responses carry it back
string request_id
string planner     # nmpc | cmpc | drcmpc
string model       # "" (the default model), "name" or "name@version"
State ego
Control u_prev
Obstacle[] obstacles
bool has_v_ref
float64 v_ref      # [m/s]
bool has_epsilon
float64 epsilon
bool epsilon_from_model  # use the model's per-step radii ("epsilon": "model" in JSON)
bool has_alpha
float64 alpha
bool has_d_safe
float64 d_safe     # [m^2] squared safety distance
bool report_support  # drcmpc: also send each obstacle's support per step
