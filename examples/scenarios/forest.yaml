# Forest (thesis Table 3.1): a dense, seeded random forest: about 30 % of
# the cells hold a shrub (1 - 4 m, occludes) or a tree (5.5 - 12 m, blocks
# flight). Three actors walk winding trails that cross; only two drones.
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
name: forest
profile: native
time:
  horizon: 20
  step: 1.0
height_map:
  cell_size: 1.0
  origin: [0.0, 0.0]
  npy: forest-map.npy
lattice:
  headings: 8
  heading_zero_yaw: 0.0
  start_heading: nearest
  motion: dynamic
actors:
  - name: ranger
    shape: {type: cylinder, sides: 8, radius: 0.35, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [1.0, 8.0, -0.464]
      - [1.984, 7.508, -0.464]
      - [2.968, 7.016, -0.464]
      - [3.961, 6.545, -0.371]
      - [5.023, 6.267, -0.134]
      - [6.119, 6.263, 0.127]
      - [7.182, 6.535, 0.366]
      - [8.164, 7.028, 0.553]
      - [9.09, 7.621, 0.51]
      - [10.096, 8.062, 0.306]
      - [11.174, 8.264, 0.058]
      - [12.268, 8.184, -0.201]
      - [13.31, 7.841, -0.425]
      - [14.327, 7.425, -0.276]
      - [15.412, 7.269, -0.002]
      - [16.498, 7.419, 0.272]
      - [17.513, 7.837, 0.497]
      - [18.43, 8.444, 0.656]
      - [19.308, 9.105, 0.609]
      - [20.233, 9.701, 0.535]
  - name: hiker
    shape: {type: box, length: 0.5, width: 0.6, height: 1.8}
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [14.0, 1.0, 1.816]
      - [13.709, 2.164, 1.816]
      - [13.418, 3.328, 1.816]
      - [13.144, 4.496, 1.743]
      - [13.046, 5.691, 1.562]
      - [13.164, 6.883, 1.383]
      - [13.485, 8.038, 1.219]
      - [13.978, 9.131, 1.081]
      - [14.602, 10.156, 1.006]
      - [15.166, 11.213, 1.164]
      - [15.531, 12.354, 1.365]
      - [15.642, 13.546, 1.593]
      - [15.478, 14.732, 1.819]
      - [15.069, 15.859, 2.008]
      - [14.595, 16.96, 1.904]
      - [14.294, 18.12, 1.744]
      - [14.183, 19.314, 1.585]
      - [14.256, 20.51, 1.437]
      - [14.494, 21.685, 1.308]
      - [14.866, 22.826, 1.228]
  - name: scout
    shape:
      type: mesh
      vertices: [[0.35, 0.0, 0.0], [-0.25, 0.3, 0.0], [-0.25, -0.3, 0.0], [0.35, 0.0, 1.7], [-0.25, 0.3, 1.7], [-0.25, -0.3, 1.7]]
      triangles: [[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5], [3, 4, 5], [0, 2, 1]]
      faces: [[0, 1], [2, 3], [4, 5], [6], [7]]
    safety_radius: 0.5
    trajectory:  # [x, y, yaw] per step
      - [28.5, 27.0, -2.715]
      - [27.362, 26.483, -2.715]
      - [26.224, 25.965, -2.715]
      - [25.095, 25.429, -2.657]
      - [24.021, 24.792, -2.556]
      - [23.016, 24.049, -2.456]
      - [22.088, 23.213, -2.361]
      - [21.241, 22.294, -2.271]
      - [20.4, 21.371, -2.423]
      - [19.362, 20.681, -2.683]
      - [18.187, 20.265, -2.911]
      - [16.951, 20.09, -3.084]
      - [15.702, 20.104, 3.07]
      - [14.461, 20.256, 2.986]
      - [13.221, 20.41, 3.061]
      - [11.972, 20.454, -3.126]
      - [10.726, 20.365, -3.012]
      - [9.501, 20.124, -2.88]
      - [8.32, 19.716, -2.736]
      - [7.214, 19.138, -2.583]
drones:
  - name: d0
    start: [2.5, 14.5, 5.0, -0.205]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: d1
    start: [22.5, 2.5, 5.0, 2.271]  # [x, y, z, yaw]
    camera: {focal_px: 2500.0, width: 4000, height: 3000, tilt: 1.4}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
