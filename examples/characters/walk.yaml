# CesiumMan (Khronos glTF sample, CC-BY 4.0 by Cesium; ../shared/assets/khronos)
# walks east past a wall: the set is a height map, the character comes from
# its own file, its in-place walk cycle looped along the trajectory, and
# two native drones film it. Needs ../shared beside the repository.
#   vp4d plan examples/characters/walk.yaml --out out/walk
format: vp4d-scenario
version: 1
name: cesium-walk
profile: native
time:
  horizon: 12
  step: 1.0
height_map:
  cell_size: 1.0
  origin: [0.0, 0.0]
  heights:
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 2.5, 2.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 2.5, 2.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 4.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
lattice:
  headings: 8
  motion: dynamic
render_scale: 0.1
actors:
  - name: cesium
    file: ../../../shared/assets/khronos/CesiumMan.gltf
    faces: parts
    loop: true
    safety_radius: 0.6
    trajectory:  # [x, y, yaw] per step
      - [3.000, 5.000, 1.721]
      - [4.000, 5.234, 1.709]
      - [5.000, 5.430, 1.675]
      - [6.000, 5.559, 1.625]
      - [7.000, 5.600, 1.566]
      - [8.000, 5.546, 1.508]
      - [9.000, 5.405, 1.460]
      - [10.000, 5.201, 1.429]
      - [11.000, 4.965, 1.421]
      - [12.000, 4.734, 1.436]
      - [13.000, 4.546, 1.473]
      - [14.000, 4.429, 1.525]
drones:
  - name: south
    start: [6.5, 1.5, 2.0, 1.2]
    camera: {focal_px: 2200.0, width: 4000, height: 3000, tilt: 1.35}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
  - name: north
    start: [4.5, 9.5, 2.5, -1.3]
    camera: {focal_px: 2200.0, width: 4000, height: 3000, tilt: 1.3}
    limits: {max_speed: 1.5, max_yaw_rate: 0.8}
    safety_radius: 0.4
