# Large (thesis Table 3.1): 18 drones film six actors crossing a series of
# short walls (1.5 - 4.5 m, all below the 5 m flight altitude): the walls
# occlude but never block flight. Three actors walk east, three west,
# through 3 m gaps; three drones start near each actor.
#
# Time step 1.0 s; drones at z = 5 m with max_speed 1.5 m/s and max_yaw_rate
# 0.8 rad/s: on the dynamic lattice (motion: dynamic) a drone flies at most one
# 1 m cell (1.41 m diagonally) a step within 3 m/s^2, and turns one of 16
# headings (the 8 refined) a step (the thesis's 0.3 s steps would be under a
# cell per step on 1 m cells).
# Camera: focal 2500 px, 4000 x 3000 px, tilt 1.4 rad from straight down.
# Actors walk 1.0 - 1.5 m/s on free ground, yaw along the walking direction
# (yaw 0 = +x, counter-clockwise); safety radii: actors 0.5 m, drones 0.4 m.
# Written by generate.py (python3 examples/scenarios/generate.py).
format: vp4d-scenario
version: 1
name: large
profile: native
time:
  horizon: 10
  step: 1.0
height_map:
  cell_size: 1.0
  origin: [0.0, 0.0]
  layout: xy
  csv: large-map.csv
lattice:
  headings: 8
  heading_zero_yaw: 0.0
  start_heading: nearest
  motion: dynamic
actors:
  - name: walker0
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [3.0, 2.5, 0.075]
      - [4.496, 2.612, 0.075]
      - [5.993, 2.697, 0.019]
      - [7.492, 2.662, -0.065]
      - [8.983, 2.502, -0.14]
      - [10.476, 2.36, -0.039]
      - [11.975, 2.386, 0.073]
      - [13.464, 2.564, 0.123]
      - [14.958, 2.686, 0.04]
      - [16.458, 2.682, -0.045]
  - name: walker1
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [27.0, 7.5, 3.067]
      - [25.504, 7.612, 3.067]
      - [24.007, 7.697, 3.123]
      - [22.508, 7.662, -3.076]
      - [21.017, 7.502, -3.002]
      - [19.524, 7.36, -3.102]
      - [18.025, 7.386, 3.069]
      - [16.536, 7.564, 3.018]
      - [15.042, 7.686, 3.102]
      - [13.542, 7.682, -3.097]
  - name: walker2
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8, faces: triangles}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [3.0, 12.5, 0.075]
      - [4.496, 12.612, 0.075]
      - [5.993, 12.697, 0.019]
      - [7.492, 12.662, -0.065]
      - [8.983, 12.502, -0.14]
      - [10.476, 12.36, -0.039]
      - [11.975, 12.386, 0.073]
      - [13.464, 12.564, 0.123]
      - [14.958, 12.686, 0.04]
      - [16.458, 12.682, -0.045]
  - name: walker3
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [27.0, 17.5, 3.067]
      - [25.504, 17.612, 3.067]
      - [24.007, 17.697, 3.123]
      - [22.508, 17.662, -3.076]
      - [21.017, 17.502, -3.002]
      - [19.524, 17.36, -3.102]
      - [18.025, 17.386, 3.069]
      - [16.536, 17.564, 3.018]
      - [15.042, 17.686, 3.102]
      - [13.542, 17.682, -3.097]
  - name: walker4
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [3.0, 22.5, 0.075]
      - [4.496, 22.612, 0.075]
      - [5.993, 22.697, 0.019]
      - [7.492, 22.662, -0.065]
      - [8.983, 22.502, -0.14]
      - [10.476, 22.36, -0.039]
      - [11.975, 22.386, 0.073]
      - [13.464, 22.564, 0.123]
      - [14.958, 22.686, 0.04]
      - [16.458, 22.682, -0.045]
  - name: walker5
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [27.0, 27.5, 3.067]
      - [25.504, 27.612, 3.067]
      - [24.007, 27.697, 3.123]
      - [22.508, 27.662, -3.076]
      - [21.017, 27.502, -3.002]
      - [19.524, 27.36, -3.102]
      - [18.025, 27.386, 3.069]
      - [16.536, 27.564, 3.018]
      - [15.042, 27.686, 3.102]
      - [13.542, 27.682, -3.097]
drones:
  - name: d0
    start: [1.5, 1.5, 5.0, 0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d1
    start: [1.5, 3.5, 5.0, -0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d2
    start: [5.5, 4.5, 5.0, -2.467]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d3
    start: [28.5, 6.5, 5.0, 2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d4
    start: [28.5, 8.5, 5.0, -2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d5
    start: [24.5, 9.5, 5.0, -0.675]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d6
    start: [1.5, 11.5, 5.0, 0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d7
    start: [1.5, 13.5, 5.0, -0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d8
    start: [5.5, 14.5, 5.0, -2.467]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d9
    start: [28.5, 16.5, 5.0, 2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d10
    start: [28.5, 18.5, 5.0, -2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d11
    start: [24.5, 19.5, 5.0, -0.675]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d12
    start: [1.5, 21.5, 5.0, 0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d13
    start: [1.5, 23.5, 5.0, -0.588]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d14
    start: [5.5, 24.5, 5.0, -2.467]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d15
    start: [28.5, 26.5, 5.0, 2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d16
    start: [28.5, 28.5, 5.0, -2.554]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d17
    start: [24.5, 29.5, 5.0, -0.675]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
