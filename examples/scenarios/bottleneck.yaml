# Bottleneck (thesis Table 3.1): two 3 m corridors from the west merge into
# one 2 m gap between 7 - 8 m walls (a funnel; the walls reach the map
# edges, so nothing flies around it). Two actors in each corridor zip
# into the gap in turn; two drones follow in each corridor.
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
name: bottleneck
profile: native
time:
  horizon: 11
  step: 1.0
height_map:
  cell_size: 1.0
  origin: [0.0, 0.0]
  layout: yx
  csv: bottleneck-map.csv
lattice:
  headings: 8
  heading_zero_yaw: 0.0
  start_heading: nearest
  motion: dynamic
actors:
  - name: n1
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [12.504, 16.664, -0.588]
      - [13.502, 15.998, -0.588]
      - [14.526, 15.375, -0.435]
      - [15.673, 15.038, -0.136]
      - [16.871, 15.0, 0.0]
      - [18.071, 15.0, 0.0]
      - [19.271, 15.0, 0.0]
      - [20.471, 15.0, 0.0]
      - [21.671, 15.0, 0.0]
      - [22.871, 15.0, 0.0]
      - [24.071, 15.0, 0.0]
  - name: s1
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [11.256, 12.504, 0.588]
      - [12.254, 13.169, 0.588]
      - [13.253, 13.835, 0.588]
      - [14.258, 14.489, 0.507]
      - [15.377, 14.91, 0.21]
      - [16.571, 15.0, 0.0]
      - [17.771, 15.0, 0.0]
      - [18.971, 15.0, 0.0]
      - [20.171, 15.0, 0.0]
      - [21.371, 15.0, 0.0]
      - [22.571, 15.0, 0.0]
  - name: n2
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [10.008, 18.328, -0.588]
      - [11.006, 17.663, -0.588]
      - [12.005, 16.997, -0.588]
      - [13.003, 16.331, -0.588]
      - [14.002, 15.666, -0.565]
      - [15.087, 15.163, -0.285]
      - [16.271, 15.0, -0.014]
      - [17.471, 15.0, 0.0]
      - [18.671, 15.0, 0.0]
      - [19.871, 15.0, 0.0]
      - [21.071, 15.0, 0.0]
  - name: s2
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [8.76, 10.84, 0.588]
      - [9.758, 11.505, 0.588]
      - [10.757, 12.171, 0.588]
      - [11.755, 12.837, 0.588]
      - [12.753, 13.502, 0.588]
      - [13.752, 14.168, 0.588]
      - [14.802, 14.742, 0.361]
      - [15.971, 14.991, 0.064]
      - [17.171, 15.0, 0.0]
      - [18.371, 15.0, 0.0]
      - [19.571, 15.0, 0.0]
drones:
  - name: d0
    start: [6.5, 21.5, 5.0, -0.653]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d1
    start: [8.5, 20.5, 5.0, -0.702]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d2
    start: [5.5, 8.5, 5.0, 0.6]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d3
    start: [7.5, 9.5, 5.0, 0.633]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
