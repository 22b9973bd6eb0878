# Merge (thesis Table 3.1): an L-shaped street around the corner of a 9 m
# block. One actor walks north then turns east (outer lane), the other
# walks west then turns south (inner lane): they pass each other at the
# corner around t = 11, where the drones can hand them over.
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
name: merge
profile: native
time:
  horizon: 17
  step: 1.0
height_map:
  cell_size: 1.0
  origin: [0.0, 0.0]
  npy: merge-map.npy
lattice:
  headings: 8
  heading_zero_yaw: 0.0
  start_heading: nearest
  motion: dynamic
actors:
  - name: northbound
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [7.0, 7.0, 1.571]
      - [7.0, 8.2, 1.571]
      - [7.0, 9.4, 1.571]
      - [7.0, 10.6, 1.571]
      - [7.0, 11.8, 1.571]
      - [7.0, 13.0, 1.571]
      - [7.0, 14.2, 1.571]
      - [7.0, 15.4, 1.571]
      - [7.0, 16.6, 1.571]
      - [7.0, 17.8, 1.571]
      - [7.0, 19.0, 1.551]
      - [7.248, 20.161, 1.068]
      - [8.164, 20.888, 0.307]
      - [9.353, 21.0, 0.0]
      - [10.553, 21.0, 0.0]
      - [11.753, 21.0, 0.0]
      - [12.953, 21.0, 0.0]
  - name: westbound
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [24.0, 19.5, 3.142]
      - [22.8, 19.5, 3.142]
      - [21.6, 19.5, 3.142]
      - [20.4, 19.5, 3.142]
      - [19.2, 19.5, 3.142]
      - [18.0, 19.5, 3.142]
      - [16.8, 19.5, 3.142]
      - [15.6, 19.5, 3.142]
      - [14.4, 19.5, 3.142]
      - [13.2, 19.5, 3.142]
      - [12.0, 19.5, 3.142]
      - [10.8, 19.493, -3.059]
      - [9.758, 18.986, -2.192]
      - [9.5, 17.835, -1.576]
      - [9.5, 16.635, -1.571]
      - [9.5, 15.435, -1.571]
      - [9.5, 14.235, -1.571]
drones:
  - name: d0
    start: [5.5, 3.5, 5.0, 1.166]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d1
    start: [10.5, 4.5, 5.0, 2.521]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d2
    start: [27.5, 22.5, 5.0, -2.433]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d3
    start: [27.5, 18.5, 5.0, 2.863]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
