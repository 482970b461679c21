# Topic /drcmpc/plan_response: the answer to one PlanRequest (the JSON response of docs/api.md).
string client_id
string request_id
string status      # solved | solved_soft | fallback | invalid | busy
string message
string field       # for invalid requests: the offending field, e.g. "ego.v"
string planner
string model_name  # "" when no model was used (nmpc)
int32 model_version
Control[] controls
State[] states
ObstaclePrediction[] obstacles
Float64Sequence[] risk           # per obstacle and step; -inf: a vacuous bound
float64[] epsilon
Float64Sequence[] epsilon_effective
int32 iterations
float64 solve_ms
float64 cost
float64 max_slack
string solver_status
bool warm_started
PlanAttempt[] attempts
string dr_support   # drcmpc: samples | reachable ("" for nmpc and cmpc)
Float64Sequence[] dr_support_margin  # reachable: radius margin per obstacle and step
string fallback_cause  # fallback: not_converged | check_rejected | internal_error | worker_lost | deadline ("" otherwise)
StepSupport[] support  # report_support: per obstacle and step, obstacle by obstacle
Float64Sequence[] saturation_radius          # drcmpc: per obstacle and step
Float64Sequence[] distance_to_distributions  # drcmpc: per obstacle and step
string dr_centre         # drcmpc: distribution | embedding ("" for nmpc and cmpc)
float64 dr_kernel_length  # [m] drcmpc: the length scale of the ball's kernel
