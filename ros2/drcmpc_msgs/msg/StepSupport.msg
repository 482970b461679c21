# The support of one obstacle's DR row at one step (JSON obstacles[obstacle].support[step]),
# sent in PlanResponse's flat support list, obstacle by obstacle and step by step.
int32 obstacle  # index into PlanResponse's obstacles
int32 step      # i - 1 for step i of the horizon
Point[] samples    # [m] the CKME's sample positions
float64[] weights  # the ball's centre on the support (samples first, then cells)
bool has_box       # the reachable support: box_lo, box_hi and cells are set
Point box_lo       # [m]
Point box_hi       # [m]
Point[] cells      # [m] the reachable cells' centres
