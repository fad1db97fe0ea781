# The SITL world's truth for two_walls.plan.yaml (kept apart from the plan, which must not give
# the answer away): the true wall thickness at each point. S-03 has corroded below its
# t_required (9.5 mm); W-02 is still above its t_required (7.0 mm) but thinning fast.
plan: two_walls.plan.yaml      # relative to this file
default_thickness: 12.7        # mm, away from every point
point_radius: 0.1              # m: the probe reads a point's thickness within this of it
thickness:
  S-01: 12.45
  S-02: 12.40
  S-03: 9.20
  S-04: 12.60
  S-05: 12.35
  S-06: 12.70
  W-01: 9.30
  W-02: 7.45
  W-03: 9.45
  W-04: 9.40
