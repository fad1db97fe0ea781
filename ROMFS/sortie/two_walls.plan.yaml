# Example inspection plan (`make sitl MISSION=sortie`): a 10-point survey on two walls of a
# mock-up building corner, 4 m north of the take-off point. Format: lib/sortie/README.md.
# World frame: NED metres from the take-off point; thickness in mm; dates YYYY-MM-DD.
name: mock-up corner, two walls
installed: 2012-06-01          # the nominal thickness is the initial reading at this date
structure:
  - id: south_face             # faces the take-off point
    type: wall
    center: [4.0, 1.5, -2.0]
    normal: [-1, 0, 0]
    width: 5.0                 # east -1 .. 4
    height: 4.0                # ground to 4 m up
  - id: west_face
    type: wall
    center: [6.5, -1.0, -2.0]
    normal: [0, -1, 0]
    width: 5.0                 # north 4 .. 9
    height: 4.0
defaults:
  force: 3.5                   # N
  standoff: 0.02               # m, probe tip at home to the surface
limits:
  battery_reserve: 0.30        # fraction left on landing
  max_wind: 8.0                # m/s
  time_budget: 900             # s, take-off to landing
flight:
  takeoff_altitude: 1.5
  clearance: 1.0
  cruise_speed: 1.0
  max_tries: 3
  reseat_offset: 0.01
  order: listed
report:
  max_interval_years: 10
  flag_remaining_life_years: 4
points:
  - {id: S-01, surface: south_face, position: [4.0, 3.0, -1.5], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     readings: [{date: 2020-06-01, thickness: 12.5}]}
  - {id: S-02, surface: south_face, position: [4.0, 2.0, -1.5], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     readings: [{date: 2016-06-01, thickness: 12.6}, {date: 2020-06-01, thickness: 12.5}]}
  - {id: S-03, surface: south_face, position: [4.0, 1.0, -1.5], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     readings: [{date: 2016-06-01, thickness: 11.9}, {date: 2020-06-01, thickness: 10.9}]}
  - {id: S-04, surface: south_face, position: [4.0, 0.0, -1.5], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     force: 3.0}
  - {id: S-05, surface: south_face, position: [4.0, 0.5, -2.2], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     readings: [{date: 2020-06-01, thickness: 12.4}]}
  - {id: S-06, surface: south_face, position: [4.0, 2.5, -2.2], normal: [-1, 0, 0], nominal: 12.7, t_required: 9.5,
     standoff: 0.03}
  - {id: W-01, surface: west_face, position: [5.0, -1.0, -1.5], normal: [0, -1, 0], nominal: 9.5, t_required: 7.0,
     readings: [{date: 2020-06-01, thickness: 9.4}]}
  - {id: W-02, surface: west_face, position: [6.0, -1.0, -1.5], normal: [0, -1, 0], nominal: 9.5, t_required: 7.0,
     readings: [{date: 2016-06-01, thickness: 9.0}, {date: 2020-06-01, thickness: 8.4}]}
  - {id: W-03, surface: west_face, position: [7.0, -1.0, -1.5], normal: [0, -1, 0], nominal: 9.5, t_required: 7.0,
     readings: [{date: 2020-06-01, thickness: 9.5}]}
  - {id: W-04, surface: west_face, position: [8.0, -1.0, -2.0], normal: [0, -1, 0], nominal: 9.5, t_required: 7.0}
