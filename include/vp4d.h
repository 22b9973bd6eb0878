/*
 * vp4d: occlusion-aware view planning for camera drones (C ABI).
 *
 * Conventions for every function below:
 * - Fallible calls return a vp4d_status (VP4D_STATUS_OK = 0). Outputs are
 *   written only on success; buffer-filling calls always report the required
 *   length in *len and return VP4D_STATUS_BUFFER_TOO_SMALL when it does not fit.
 *   An output buffer may be NULL when its capacity is 0: the call then only
 *   reports the length (OK when nothing needs to be written).
 * - vp4d_last_error_message() explains the last failure on the calling thread.
 * - Every pointer argument is checked for NULL (VP4D_STATUS_NULL_ARGUMENT)
 *   and for alignment (VP4D_STATUS_INVALID_ARGUMENT). What vp4d cannot check
 *   is the caller's part, the pointer rules (the library's soundness rests
 *   on them; its sources cite them by name):
 *   "handle": a vp4d_world*, vp4d_world_builder*, vp4d_coverage*,
 *     vp4d_plan*, vp4d_replanner*, vp4d_smooth*, vp4d_image_model* or
 *     vp4d_grouping* is NULL or was returned by its constructor and not yet
 *     passed to its _free. Objects are owned by the caller from the call
 *     that creates them until their _free (every _free(NULL) is a no-op),
 *     and must not be used during or after it.
 *   "in": a non-NULL input pointer points to initialised data of its type,
 *     and a (pointer, length) pair to that many elements (NULL is allowed
 *     when the length is 0 unless the function says otherwise); the caller
 *     does not change them during the call.
 *   "out": a non-NULL output pointer is writable for its type (it need not
 *     be initialised), and a (pointer, capacity) pair for that many
 *     elements; outputs overlap neither each other nor any input, and
 *     nothing else reads or writes them during the call.
 *   "string": a char* argument is NUL-terminated UTF-8.
 *   "struct_size": a struct that starts with struct_size has it set by
 *     the caller to sizeof(the struct) as the caller's header declares it,
 *     before any call reads or fills it (a _desc_init call too: it fills
 *     the struct like any output), so that fields can be added later:
 *     - an input (a _desc) is read up to the caller's size: an older,
 *       smaller struct gets the defaults of the fields it lacks; a larger
 *       one, from a newer header, is accepted only when its bytes past this
 *       library's size are all 0 (else INVALID_ARGUMENT naming the byte);
 *     - an output (a struct a call fills) is written up to the smaller of
 *       the caller's size and this library's, and nothing past it, and its
 *       struct_size is set to the number of bytes written, so a struct
 *       reused for the next call never claims more than the caller has;
 *     - a struct that grew names its first size (VP4D_PLAN_DESC_SIZE_V1,
 *       VP4D_PLAN_SUMMARY_SIZE_V1); a size below a struct's first, or above
 *       VP4D_MAX_STRUCT_SIZE, is refused before the rest is read;
 *     - an array of structs (vp4d_evaluate_trajectories) has the stride of
 *       its first element's struct_size, which every element repeats.
 *   "callback": a callback pointer is NULL or a function of its type; vp4d
 *     calls it only during the call that received it, on the calling
 *     thread, with the user pointer given beside it, and it must return
 *     normally (no longjmp, no C++ exception: an unwinding callback aborts).
 * - Lifetimes: vp4d never keeps a pointer to caller memory after a call
 *   returns (inputs are copied); pointers that vp4d returns say how long
 *   they stay valid (static strings: the whole process).
 * - Threads: worlds, coverage engines, plans, smoothings, image models and
 *   groupings are immutable and may be used from many threads at once; a
 *   builder and a replanner need exclusive access (one call at a time; they
 *   may move between threads). Every other call is
 *   thread-safe. Internal worker threads are an option; 0 means only the
 *   calling thread.
 * - No panic crosses this boundary: an internal bug returns VP4D_STATUS_PANIC.
 * - Units: metres, radians, seconds; z up; yaw 0 along +x, counter-clockwise.
 *
 * Naming rules (ABI 2):
 * - Functions are vp4d_<object>_<verb> (vp4d_plan_run, vp4d_world_free); a
 *   function that copies something out of an object is
 *   vp4d_<object>_get_<what> (vp4d_plan_get_summary,
 *   vp4d_smooth_get_samples). Library-wide calls are vp4d_<verb>
 *   (vp4d_evaluate, vp4d_set_memory_budget, vp4d_get_memory_budget).
 * - Types: opaque objects vp4d_<object>; plain structs are nouns without a
 *   suffix: inputs vp4d_<thing>_desc (each with vp4d_<thing>_desc_init),
 *   outputs vp4d_<thing>_info or their own noun (vp4d_plan_summary,
 *   vp4d_violation, vp4d_sample); no _t. Constants VP4D_<GROUP>_<NAME>.
 * - One name per meaning in every struct: a camera is a vp4d_camera
 *   (width, height, focal_px, cx, cy); a ground pose vp4d_pose2; poses and
 *   their count are poses and steps (poses_len where the count is not the
 *   world's horizon); sizes of the map map_nx, map_ny; durations in
 *   seconds with _seconds (step_seconds, wall_seconds), except the
 *   replanner's per-tick budget, budget_ms, in the milliseconds engines
 *   budget frames in; radii safety_radius; display names name.
 * - Defaults: a _desc_init writes the default of every field, and NULL for
 *   a whole _desc means those defaults. A default that is not a fixed value
 *   (the world's render scale, each drone's own limits, the drone's camera)
 *   is spelled 0, and only where 0 is itself a value a caller may want (a
 *   bonus or a radius of 0) does a has_<field> flag (0 by default) say that
 *   the field is set. No field uses a negative value to mean "default".
 */

#ifndef VP4D_H
#define VP4D_H

/* Generated by cbindgen from src/ffi: do not edit; regenerate with VP4D_BLESS=1 cargo test --test header. */

#include <stddef.h>
#include <stdint.h>

/**
 * Where a model came from (`vp4d_image_model_info.source`): a COLMAP
 * text model (`cameras.txt`, `images.txt`, optional `points3D.txt`).
 */
#define VP4D_MODEL_SOURCE_COLMAP_TEXT 0

/**
 * A COLMAP binary model (`cameras.bin`, `images.bin`, optional `points3D.bin`).
 */
#define VP4D_MODEL_SOURCE_COLMAP_BINARY 1

/**
 * A CSV of poses (image ids are the 0-based row numbers; no tie points).
 */
#define VP4D_MODEL_SOURCE_CSV 2

/**
 * Clustering methods (`vp4d_cluster_desc.method`): consecutive images in
 * capture order (by image name, then id; CSV rows in file order).
 */
#define VP4D_CLUSTER_SEQUENCE 0

/**
 * Cells of a square grid on the ground plane over the camera positions.
 * The plane is given or fitted to the tie points; without tie points, the
 * plane across the images' mean viewing direction is used.
 */
#define VP4D_CLUSTER_GRID 1

/**
 * K-medoids on where each image's centre ray meets the ground plane.
 * Needs a ground plane: given, or fitted to the tie points.
 */
#define VP4D_CLUSTER_RAY_GROUND 2

/**
 * K-medoids on the SfM tie points two images share (the default; needs
 * tie points, so not for CSV input).
 */
#define VP4D_CLUSTER_SHARED_POINTS 3

/**
 * Backends for `vp4d_coverage_desc.backend` and `vp4d_plan_desc.backend`:
 * a hardware GPU if this build has the GPU backend and one is found, else
 * the CPU (software GPU adapters are never chosen automatically).
 */
#define VP4D_BACKEND_AUTO 0

/**
 * The CPU renderer.
 */
#define VP4D_BACKEND_CPU 1

/**
 * The GPU renderer's compute path (wgpu: Vulkan, Metal, DX12 or GL; any
 * adapter, software ones included; `VP4D_GPU_ADAPTER` picks one by name,
 * `VP4D_GPU=off` forbids the GPU). UNSUPPORTED when the library was built
 * without it or no adapter is found. Counts equal the CPU's but for rare
 * f32 rounding at edges.
 */
#define VP4D_BACKEND_GPU 2

/**
 * The CPU reference renderer (full frame; slow, for checks).
 */
#define VP4D_BACKEND_CPU_REFERENCE 3

/**
 * The GPU renderer's raster path (for GPUs with strong raster hardware):
 * counts within a few pixels per face of the CPU's (sub-pixel snapping).
 */
#define VP4D_BACKEND_GPU_RASTER 4

/**
 * Formats for `vp4d_export_desc.format`: `drone,t,x,y,z,yaw,pitch,vx,vy,vz`
 * CSV (geo columns appended with a geo origin).
 */
#define VP4D_EXPORT_CSV 1

/**
 * JSON samples (`vp4d-samples/1`) with the smoothing report.
 */
#define VP4D_EXPORT_JSON 2

/**
 * A QGroundControl `.plan` mission (one drone; needs a geo origin).
 */
#define VP4D_EXPORT_QGC_PLAN 3

/**
 * A KML path per drone (needs a geo origin).
 */
#define VP4D_EXPORT_KML 4

/**
 * A USD stage (`.usda` text): a camera per drone, optionally the scene.
 */
#define VP4D_EXPORT_USD 5

/**
 * glTF 2.0 (`.gltf` text, or `.glb` with `binary`): camera nodes, optionally the scene.
 */
#define VP4D_EXPORT_GLTF 6

/**
 * A Litchi mission CSV (one drone; needs a geo origin).
 */
#define VP4D_EXPORT_LITCHI 7

/**
 * A DJI WPML mission `.kmz` (one drone; needs a geo origin; binary).
 */
#define VP4D_EXPORT_WPML 8

/**
 * Altitude references for `vp4d_export_desc.altitude`: the format's
 * default (ellipsoid for CSV, JSON and KML; take-off for the missions).
 */
#define VP4D_ALTITUDE_DEFAULT 0

/**
 * Above the take-off point (the ground below the drone's first waypoint).
 */
#define VP4D_ALTITUDE_TAKEOFF 1

/**
 * Geodetic: above the WGS84 ellipsoid.
 */
#define VP4D_ALTITUDE_ELLIPSOID 2

/**
 * Above the height map under the drone.
 */
#define VP4D_ALTITUDE_GROUND 3

/**
 * `vp4d_export_desc.drone`: every trajectory (for the one-drone formats,
 * only when the smoothing has one).
 */
#define VP4D_EXPORT_ALL_DRONES 4294967295

/**
 * Planners for `vp4d_plan_desc.planner`.
 */
#define VP4D_PLANNER_SEQUENTIAL 0

/**
 * Sequential greedy ignoring other drones (collisions counted).
 */
#define VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED 1

/**
 * The actor-formation baseline.
 */
#define VP4D_PLANNER_FORMATION 2

/**
 * What the scenario file asks for.
 */
#define VP4D_PLANNER_FROM_FILE 3

/**
 * Coordinated (CBS-style) planning, value iteration per drone: no breaches.
 */
#define VP4D_PLANNER_COORDINATED 4

/**
 * Coordinated planning with the best-first view search per drone (fast).
 */
#define VP4D_PLANNER_COORDINATED_SEARCH 5

/**
 * Sequential greedy with inter-robot constraints, view search per drone.
 */
#define VP4D_PLANNER_VIEW_SEARCH 6

/**
 * The myopic baseline: each drone takes the best next step only, drones in order.
 */
#define VP4D_PLANNER_MYOPIC 7

/**
 * The formation baseline tracked within each drone's limits (what it flies).
 */
#define VP4D_PLANNER_FORMATION_FLYABLE 8

/**
 * Motion models for `vp4d_plan_desc.motion`: the scenario's own
 * (`lattice.motion`; the default).
 */
#define VP4D_MOTION_FROM_FILE 0

/**
 * The dynamic lattice: velocity in the state, every step a primitive
 * within the drone's speed, acceleration and yaw limits (what is planned
 * is what is flown).
 */
#define VP4D_MOTION_DYNAMIC 1

/**
 * Hops at full speed within the speed and yaw-rate limits (the smoothing
 * re-times them to fly).
 */
#define VP4D_MOTION_LIMITS 2

/**
 * One cell and one heading a step, whatever the limits (the
 * GreedyPerspectives reference's lattice).
 */
#define VP4D_MOTION_ONE_CELL 3

/**
 * `struct_size` of a `vp4d_plan_desc` from a 0.1 header (without the
 * coordinated planners' budgets).
 */
#define VP4D_PLAN_DESC_SIZE_V1 56

/**
 * `struct_size` of a `vp4d_plan_summary` from a 0.1 header.
 */
#define VP4D_PLAN_SUMMARY_SIZE_V1 40

/**
 * `struct_size` of a `vp4d_replanner_desc` from a header before 0.4.0
 * (without `keep_out_sigmas`, `safety_filter` and `reserved`).
 */
#define VP4D_REPLANNER_DESC_SIZE_V1 48

/**
 * `vp4d_replanner_desc.predictor`: the script ahead plus the observed
 * offset and its trend, fading (the default).
 */
#define VP4D_PREDICTOR_SCRIPT 0

/**
 * `vp4d_replanner_desc.predictor`: a CTRV Kalman filter on the observed
 * poses alone, its noise estimated from its own errors.
 */
#define VP4D_PREDICTOR_OBSERVED 1

/**
 * `vp4d_simulate_desc.mode`: replan every step from the observed actors
 * (the default).
 */
#define VP4D_SIMULATE_RECEDING 0

/**
 * `vp4d_simulate_desc.mode`: plan once on the script and fly it unchanged.
 */
#define VP4D_SIMULATE_OFFLINE 1

/**
 * `vp4d_simulate_desc.predictor` (beside `VP4D_PREDICTOR_SCRIPT` and
 * `VP4D_PREDICTOR_OBSERVED`): the true future itself. No host has it; a
 * simulation with it bounds what any predictor could give.
 */
#define VP4D_PREDICTOR_ORACLE 2

/**
 * What a failed clearance check came too close to (`vp4d_violation.kind`).
 */
#define VP4D_VIOLATION_MAP 0

/**
 * A height-map box or a set mesh.
 */
#define VP4D_VIOLATION_SET 1

/**
 * An actor (`other` is its index).
 */
#define VP4D_VIOLATION_ACTOR 2

/**
 * Another drone (`other` is its trajectory).
 */
#define VP4D_VIOLATION_DRONE 3

/**
 * Major version of this header (checked against Cargo.toml by the tests).
 */
#define VP4D_VERSION_MAJOR 0

/**
 * Minor version.
 */
#define VP4D_VERSION_MINOR 5

/**
 * Patch version.
 */
#define VP4D_VERSION_PATCH 0

/**
 * Version of the binary interface: bumped on any incompatible change.
 */
#define VP4D_ABI_VERSION 2

/**
 * Most bytes a caller's `struct_size` may claim: no vp4d struct comes near
 * it, so a larger value is garbage, refused before anything past the
 * struct's own size is read.
 */
#define VP4D_MAX_STRUCT_SIZE 4096

/**
 * Most set triangles a world may have over all its meshes
 * (`vp4d_world_builder_add_mesh`): 2^24.
 */
#define VP4D_MAX_SET_TRIANGLES 16777216

/**
 * Most triangles of one mesh actor (`vp4d_world_builder_add_mesh_actor`): 2^20.
 */
#define VP4D_MAX_MESH_ACTOR_TRIANGLES 1048576

/**
 * Text formats for `vp4d_world_load_from_memory`.
 */
#define VP4D_FORMAT_YAML 0

/**
 * JSON.
 */
#define VP4D_FORMAT_JSON 1

/**
 * TOML.
 */
#define VP4D_FORMAT_TOML 2

/**
 * Actor shapes for `vp4d_actor_desc.shape`.
 */
#define VP4D_SHAPE_BOX 0

/**
 * A regular polygonal cylinder.
 */
#define VP4D_SHAPE_CYLINDER 1

/**
 * A box actor's coverage faces (`vp4d_actor_desc.box_faces`): one per
 * side, 6 (the default).
 */
#define VP4D_BOX_FACES_SIDES 0

/**
 * One per triangle of the sides' split, 12.
 */
#define VP4D_BOX_FACES_TRIANGLES 1

/**
 * `struct_size` of a `vp4d_drone_desc` from a header before 0.3.0 (without
 * `max_yaw_acceleration`).
 */
#define VP4D_DRONE_DESC_SIZE_V1 112

/**
 * `struct_size` of a `vp4d_mesh_actor_desc` from a header before 0.5.0
 * (without `frames`, `face_names` and `face_count`).
 */
#define VP4D_MESH_ACTOR_DESC_SIZE_V1 88

/**
 * A pixel-density engine on one world. Opaque; immutable, so one engine
 * may be queried from many threads at once.
 */
typedef struct vp4d_coverage vp4d_coverage;

/**
 * A grouping of a model's images (`vp4d_cluster_run`). Opaque; immutable,
 * safe to use from many threads at once through `const vp4d_grouping*`.
 * It holds its own copy of the image ids: the model may be freed first.
 */
typedef struct vp4d_grouping vp4d_grouping;

/**
 * A loaded image model (a COLMAP reconstruction or a CSV of poses).
 * Opaque; immutable once loaded, safe to use from many threads at once
 * through `const vp4d_image_model*`.
 */
typedef struct vp4d_image_model vp4d_image_model;

/**
 * A finished plan. Opaque; immutable, safe to read from many threads.
 */
typedef struct vp4d_plan vp4d_plan;

/**
 * A receding-horizon replanner on one world. Opaque; needs exclusive
 * access (one call at a time; it may move between threads).
 */
typedef struct vp4d_replanner vp4d_replanner;

/**
 * A finished simulation. Opaque and immutable: any number of threads may
 * read one at once.
 */
typedef struct vp4d_simulation vp4d_simulation;

/**
 * A smoothed plan. Opaque; immutable, safe to read from many threads.
 */
typedef struct vp4d_smooth vp4d_smooth;

/**
 * An immutable world (and the planner settings of its file). Opaque.
 *
 * Safe to use from many threads at once through `const vp4d_world*`.
 */
typedef struct vp4d_world vp4d_world;

/**
 * A world under construction. Opaque; needs exclusive access.
 */
typedef struct vp4d_world_builder vp4d_world_builder;

/**
 * Result of every fallible call; 0 is success. Values are never reused.
 */
typedef int32_t vp4d_status;

/**
 * Counts of a model, from `vp4d_image_model_get_info`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_image_model_info)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * `VP4D_MODEL_SOURCE_*`.
   */
  uint32_t source;
  /**
   * Registered images.
   */
  uint32_t images;
  /**
   * Cameras (intrinsics shared by images).
   */
  uint32_t cameras;
  /**
   * SfM tie points (0 without `points3D` and for CSV input).
   */
  uint64_t points;
} vp4d_image_model_info;

/**
 * Options of `vp4d_cluster_run`; fill with `vp4d_cluster_desc_init`, then
 * set exactly one of `size` and `clusters`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_cluster_desc)`.
   */
  uint32_t struct_size;
  /**
   * `VP4D_CLUSTER_*` (default `VP4D_CLUSTER_SHARED_POINTS`).
   */
  uint32_t method;
  /**
   * Groups of exactly this many images, within 1..=images (groups may
   * overlap, and a few images may be in none; see each method); 0 when
   * `clusters` is set. Default 0.
   */
  uint32_t size;
  /**
   * This many clusters, within 1..=images, that partition the images
   * (grid: empty cells give none, so there can be fewer); 0 when `size`
   * is set. Default 0.
   */
  uint32_t clusters;
  /**
   * Seed of the K-medoids initialisation and of the ground-plane fit
   * (default 0): the same seed gives the same grouping.
   */
  uint64_t seed;
  /**
   * 1: use `ground` as the ground plane; 0 (default): fit one to the
   * tie points (none without at least 3 of them: ray-ground then fails,
   * grid uses the plane across the mean viewing direction).
   */
  uint32_t has_ground;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * The ground plane `a x + b y + c z + d = 0` as `{a, b, c, d}`, in the
   * model's world frame: finite, `(a, b, c)` non-zero (any length; its
   * sign does not matter). Read only when `has_ground` is 1.
   */
  double ground[4];
} vp4d_cluster_desc;

/**
 * A grouping's counts and quality measures, from `vp4d_grouping_get_info`.
 * The means are over the groups of two or more images, of every pair of
 * images in a group.
 */
typedef struct {
  /**
   * `sizeof(vp4d_grouping_info)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * The `VP4D_CLUSTER_*` method that made it.
   */
  uint32_t method;
  /**
   * Number of groups (indices 0..groups of `vp4d_grouping_get_group`).
   */
  uint32_t groups;
  /**
   * 1: `vp4d_grouping_get_medoids` gives one medoid per group
   * (ray-ground, shared-points); 0: none (sequence, grid).
   */
  uint32_t has_medoids;
  /**
   * 1: `mean_shared_points` is set (the model has tie points); 0: it is 0.
   */
  uint32_t has_shared_points;
  /**
   * 1: `mean_footprint_overlap` is set (there was a ground plane); 0: it is 0.
   */
  uint32_t has_footprint_overlap;
  /**
   * 1: `ground` holds the ground plane used (given or fitted); 0: there
   * was none, and `ground` is zeros.
   */
  uint32_t has_ground;
  /**
   * Images in no group.
   */
  uint32_t images_in_no_group;
  /**
   * Images in more than one group.
   */
  uint32_t images_in_several_groups;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Mean number of tie points two images of a group share.
   */
  double mean_shared_points;
  /**
   * Mean angle between the viewing directions of two images of a group, degrees.
   */
  double mean_view_angle_deg;
  /**
   * Mean intersection over union of the ground footprints of two images
   * of a group, within [0, 1].
   */
  double mean_footprint_overlap;
  /**
   * The ground plane `{a, b, c, d}` (`a x + b y + c z + d = 0`, `(a, b, c)`
   * the unit normal towards the cameras).
   */
  double ground[4];
} vp4d_grouping_info;

/**
 * Options of `vp4d_coverage_new`; fill with `vp4d_coverage_desc_init`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_coverage_desc)`.
   */
  uint32_t struct_size;
  /**
   * `VP4D_BACKEND_*`.
   */
  uint32_t backend;
  /**
   * Worker threads for batches; 0 = only the caller's thread.
   */
  uint32_t threads;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Render scale in (0, 1]; 0 = the world's default (0.1 on GreedyPerspectives worlds).
   */
  double render_scale;
} vp4d_coverage_desc;

/**
 * A drone or camera pose: metres, radians (yaw 0 along +x, counter-clockwise).
 */
typedef struct {
  /**
   * x, metres.
   */
  double x;
  /**
   * y, metres.
   */
  double y;
  /**
   * Altitude, metres.
   */
  double z;
  /**
   * Heading, radians.
   */
  double yaw;
} vp4d_pose;

/**
 * One face's share of a view.
 */
typedef struct {
  /**
   * Actor index.
   */
  uint32_t actor;
  /**
   * Face index within the actor.
   */
  uint32_t face;
  /**
   * Pixels at full camera resolution.
   */
  double pixels;
  /**
   * Pixels per square metre.
   */
  double ppa;
} vp4d_face_coverage;

/**
 * Options of `vp4d_smooth_export`; fill with `vp4d_export_desc_init`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_export_desc)`.
   */
  uint32_t struct_size;
  /**
   * A `VP4D_EXPORT_*` format (default CSV).
   */
  uint32_t format;
  /**
   * A `VP4D_ALTITUDE_*` reference (default: the format's).
   */
  uint32_t altitude;
  /**
   * 1: USD and glTF carry the actors and the set too (default 0).
   */
  uint32_t with_scene;
  /**
   * 1: glTF as binary `.glb` (default 0: `.gltf` text with the buffer inline).
   */
  uint32_t binary;
  /**
   * The trajectory to write (its index in the smoothing), or
   * `VP4D_EXPORT_ALL_DRONES` (the default).
   */
  uint32_t drone;
  /**
   * 0 (default): the world's geo origin (a scenario file's `geo`; a built
   * world has none); 1: `geo_latitude` ... `geo_heading`.
   */
  uint32_t use_geo;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Sample rate, Hz, within (0, 1000]; 0 (default): 20 Hz, and for the
   * missions (QGC, Litchi, WPML) a waypoint per plan step.
   */
  double rate;
  /**
   * Degrees north, within [-90, 90] (with `use_geo` 1).
   */
  double geo_latitude;
  /**
   * Degrees east, within [-180, 180].
   */
  double geo_longitude;
  /**
   * Metres: the geodetic altitude of the ground plane z = 0 at the origin.
   */
  double geo_altitude;
  /**
   * Compass degrees of the local +y axis.
   */
  double geo_heading;
} vp4d_export_desc;

/**
 * Progress callback: `fraction` in [0, 1]; return 0 to cancel, non-zero to
 * go on. Called only during `vp4d_plan_run`, on the thread that called it,
 * with `vp4d_plan_desc.user`; it must return normally (no longjmp, no C++
 * exception) and may call vp4d functions other than `_free` on the world
 * being planned.
 */
typedef int32_t (*vp4d_progress_fn)(void *user, double fraction);

/**
 * Options of `vp4d_plan_run`; fill with `vp4d_plan_desc_init`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_plan_desc)`.
   */
  uint32_t struct_size;
  /**
   * `VP4D_PLANNER_*`.
   */
  uint32_t planner;
  /**
   * Planning rounds (> 1: round robin); 0 = the file's.
   */
  uint32_t iterations;
  /**
   * Worker threads for rendering; 0 = only the caller's thread.
   */
  uint32_t threads;
  /**
   * 1: use `stationary_bonus` as the only bonus; 0: the world's defaults.
   */
  uint32_t has_stationary_bonus;
  /**
   * `VP4D_BACKEND_*` for rendering views (0 = auto).
   */
  uint32_t backend;
  /**
   * Bonus per drone and step without motion (with `has_stationary_bonus`).
   */
  double stationary_bonus;
  /**
   * Render scale in (0, 1]; 0 = the world's default.
   */
  double render_scale;
  /**
   * Optional progress / cancel callback.
   */
  vp4d_progress_fn progress;
  /**
   * Passed to `progress` unchanged.
   */
  void *user;
  /**
   * Coordinated planners: most seconds in the constraint tree (the
   * sequential plan they start from is always made); when it runs out the
   * best breach-free plan found is returned. 0 = no limit.
   */
  double time_budget_seconds;
  /**
   * Coordinated planners: the focal factor w >= 1 (among open nodes
   * within a factor w of the best objective, the one with the fewest
   * breaches is expanded; 1 = best-first). 0 = the default (1.01).
   */
  double focal_weight;
  /**
   * Coordinated planners: most constraint-tree nodes expanded; 0 = the
   * default (200).
   */
  uint32_t coordinated_nodes;
  /**
   * `VP4D_MOTION_*`: the lattice to plan on; 0 = the file's
   * (`VP4D_MOTION_FROM_FILE`). Was `reserved` (always 0) before 0.3.0.
   */
  uint32_t motion;
} vp4d_plan_desc;

/**
 * Summary of a plan.
 */
typedef struct {
  /**
   * Set to `sizeof(vp4d_plan_summary)` by the caller; vp4d writes the
   * number of bytes it filled (the caller's size or, when that is larger,
   * its own).
   */
  uint32_t struct_size;
  /**
   * Trajectories (world drones, or formation drones).
   */
  uint32_t drones;
  /**
   * Steps per trajectory.
   */
  uint32_t steps;
  /**
   * Drones in at least one inter-robot conflict.
   */
  uint32_t collisions;
  /**
   * Mean over steps of the view reward.
   */
  double mean_view_reward;
  /**
   * The same divided by the number of drones (the thesis's Table 3.2 figure).
   */
  double mean_view_reward_per_drone;
  /**
   * Planning time, seconds.
   */
  double wall_seconds;
  /**
   * Conflicting (drone pair, step) events.
   */
  uint32_t conflict_events;
  /**
   * Coordinated planners: constraint-tree nodes expanded (0 otherwise).
   */
  uint32_t coordinated_nodes_expanded;
  /**
   * Coordinated planners: 1 when the node or time budget ran out, so the
   * plan is the best breach-free plan found by then (0 otherwise).
   */
  uint32_t coordinated_budget_exhausted;
  /**
   * Coordinated planners: 1 when the plan is the sequential plan the
   * tree started from and could not beat (0 otherwise).
   */
  uint32_t coordinated_from_incumbent;
} vp4d_plan_summary;

/**
 * A pinhole camera's intrinsics (in `vp4d_drone_desc` and
 * `vp4d_trajectory_desc`): pixels, principal point from the top-left
 * corner of the image.
 */
typedef struct {
  /**
   * Image width, pixels.
   */
  uint32_t width;
  /**
   * Image height, pixels.
   */
  uint32_t height;
  /**
   * Focal length, pixels.
   */
  double focal_px;
  /**
   * Principal point x, pixels; `cx` = `cy` = 0 (default): the image centre.
   */
  double cx;
  /**
   * Principal point y, pixels.
   */
  double cy;
} vp4d_camera;

/**
 * One trajectory for `vp4d_evaluate_trajectories`; fill with
 * `vp4d_trajectory_desc_init`, then set `poses` (and what else applies).
 */
typedef struct {
  /**
   * `sizeof(vp4d_trajectory_desc)`.
   */
  uint32_t struct_size;
  /**
   * World drone it was flown by (its camera and safety radius are the
   * defaults); on a world without drones only an index.
   */
  uint32_t drone;
  /**
   * 1: `safety_radius` below; 0 (default): the world drone's (0 without one).
   */
  uint32_t has_safety_radius;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * The camera it filmed with; `camera.width` 0 (default): the world
   * drone's camera, or on a world without drones (formation files) the
   * formation block's.
   */
  vp4d_camera camera;
  /**
   * Safety radius for conflicts, metres (with `has_safety_radius`).
   */
  double safety_radius;
  /**
   * One pose per step (`poses_len` = the world's horizon); read during
   * the call only.
   */
  const vp4d_pose *poses;
  /**
   * Number of poses.
   */
  size_t poses_len;
  /**
   * NULL: the camera's mount tilt at every step; else `poses_len` gimbal
   * pitches (camera angle below the horizon, radians, in [-pi/2, pi/2];
   * tilt = pi/2 - pitch), as `vp4d_plan_to_json` writes them.
   */
  const double *pitch;
} vp4d_trajectory_desc;

/**
 * Options of `vp4d_replanner_new`; fill with `vp4d_replanner_desc_init`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_replanner_desc)`.
   */
  uint32_t struct_size;
  /**
   * Steps per plan, at least 2 (default 10).
   */
  uint32_t horizon;
  /**
   * `VP4D_PLANNER_VIEW_SEARCH` (default), `VP4D_PLANNER_SEQUENTIAL`
   * (value iteration per drone), `VP4D_PLANNER_COORDINATED` or
   * `VP4D_PLANNER_COORDINATED_SEARCH`.
   */
  uint32_t planner;
  /**
   * `VP4D_BACKEND_*` for rendering views (default `VP4D_BACKEND_CPU`:
   * each tick makes an engine on its window, which a GPU's setup would
   * cost more than the tick).
   */
  uint32_t backend;
  /**
   * Worker threads for rendering; 0 = only the calling thread.
   */
  uint32_t threads;
  /**
   * The built-in predictor of observed actors: `VP4D_PREDICTOR_SCRIPT`
   * (0, the default: the script ahead plus the observed offset and its
   * trend, fading) or `VP4D_PREDICTOR_OBSERVED` (a constant turn-rate
   * and velocity Kalman filter on the observations alone). This field
   * was `reserved` (0) before 0.4.0.
   */
  uint32_t predictor;
  /**
   * Most milliseconds one tick may take (counted from its first
   * `vp4d_replanner_step`, or from `vp4d_replanner_tick`); 0 = no limit
   * (default 100).
   */
  double budget_ms;
  /**
   * Render scale in (0, 1]; 0 = the default (0.1, or the world's when
   * smaller).
   */
  double render_scale;
  /**
   * Largest change of an actor pose (metres; radians of heading) under
   * which a view rendered last tick is still used; 0 = exact (default).
   */
  double reuse_tolerance;
  /**
   * Since 0.4.0: how many sigmas of the prediction's uncertainty each
   * actor's keep-out grows by at each look-ahead step (default 3, at most
   * 3 m more; 0 = the safety radius alone).
   */
  double keep_out_sigmas;
  /**
   * Since 0.4.0: 1 (default) to end every tick with the safety filter
   * (the next segment of each drone checked against the latest
   * observation and replaced by a braking or evading one when it comes
   * inside a keep-out), 0 to skip it.
   */
  uint32_t safety_filter;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
} vp4d_replanner_desc;

/**
 * An actor pose on the ground.
 */
typedef struct {
  /**
   * x, metres.
   */
  double x;
  /**
   * y, metres.
   */
  double y;
  /**
   * Heading, radians.
   */
  double yaw;
} vp4d_pose2;

/**
 * A horizontal vector: metres or m/s.
 */
typedef struct {
  /**
   * x.
   */
  double x;
  /**
   * y.
   */
  double y;
} vp4d_vec2;

/**
 * What a drone is to fly at one instant (`vp4d_replanner_get_command`):
 * the reference a flight controller tracks. Metres, seconds, radians, z up.
 */
typedef struct {
  /**
   * `sizeof(vp4d_command)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * The drone.
   */
  uint32_t drone;
  /**
   * Seconds on the world's clock.
   */
  double time;
  /**
   * Position, metres.
   */
  double x;
  /**
   * Position, metres.
   */
  double y;
  /**
   * Position (altitude), metres.
   */
  double z;
  /**
   * Velocity, m/s.
   */
  double vx;
  /**
   * Velocity, m/s.
   */
  double vy;
  /**
   * Velocity, m/s.
   */
  double vz;
  /**
   * Acceleration, m/s^2.
   */
  double ax;
  /**
   * Acceleration, m/s^2.
   */
  double ay;
  /**
   * Acceleration, m/s^2.
   */
  double az;
  /**
   * Yaw, radians (0 along +x, counter-clockwise).
   */
  double yaw;
  /**
   * Yaw rate, rad/s.
   */
  double yaw_rate;
} vp4d_command;

/**
 * What the last finished tick did (`vp4d_replanner_get_info`).
 */
typedef struct {
  /**
   * `sizeof(vp4d_replanner_info)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * 1 when a tick has finished (the fields below describe it), else 0.
   */
  uint32_t has_plan;
  /**
   * 1 while a tick is observed and not finished.
   */
  uint32_t in_progress;
  /**
   * Drones (plans to copy out).
   */
  uint32_t drones;
  /**
   * Steps per plan.
   */
  uint32_t horizon;
  /**
   * 1 when the budget ran out before every drone was planned (they fly
   * their fallbacks: the previous plan shifted, else a myopic plan).
   */
  uint32_t budget_exhausted;
  /**
   * Drones whose plan is the previous tick's, shifted to now.
   */
  uint32_t shifted_drones;
  /**
   * Drones whose plan is the myopic fallback, or staying put (boxed in
   * over the window by the drones before them or the actors).
   */
  uint32_t myopic_drones;
  /**
   * The tick's time, seconds (the plans' step 0).
   */
  double time;
  /**
   * Seconds per step.
   */
  double step_seconds;
  /**
   * Wall time of the tick's work, seconds (summed over its calls; ABI 1
   * had milliseconds in `millis`).
   */
  double wall_seconds;
  /**
   * Views rendered by the tick.
   */
  uint64_t views_rendered;
  /**
   * Views carried over from the previous tick.
   */
  uint64_t views_reused;
  /**
   * Sum over the plan's steps of the view reward on the predicted actors.
   */
  double view_reward;
} vp4d_replanner_info;

/**
 * What `vp4d_simulate` runs; fill with `vp4d_simulate_desc_init`. The
 * planner and its settings come separately, in a `vp4d_plan_desc`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_simulate_desc)`.
   */
  uint32_t struct_size;
  /**
   * `VP4D_SIMULATE_RECEDING` (default) or `VP4D_SIMULATE_OFFLINE`.
   */
  uint32_t mode;
  /**
   * Receding: where the replanner gets the actors' future from:
   * `VP4D_PREDICTOR_SCRIPT` (default), `VP4D_PREDICTOR_OBSERVED` or
   * `VP4D_PREDICTOR_ORACLE`.
   */
  uint32_t predictor;
  /**
   * Receding: steps per tick's plan, at least 2 (default 10).
   */
  uint32_t horizon;
  /**
   * Receding: 1 (default) to end every tick with the safety filter, 0
   * to skip it.
   */
  uint32_t safety_filter;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Seeds the actors' deviation: runs with the same seed and deviation
   * see the same true actors (default 0).
   */
  uint64_t seed;
  /**
   * How far the true actors stray from the script, metres (the RMS of a
   * smooth offset per axis, and the scale of a time warp), >= 0
   * (default 0: the script).
   */
  double deviation;
  /**
   * Receding: most milliseconds per tick; 0 or infinity = no limit, and
   * then the run is the same on any machine (default 100).
   */
  double budget_ms;
  /**
   * Receding: how many sigmas of the prediction's uncertainty each
   * actor's keep-out grows by at each look-ahead step, >= 0 (default 3).
   */
  double keep_out_sigmas;
  /**
   * Receding: the most metres an actor's keep-out grows by, >= 0
   * (default 3).
   */
  double keep_out_cap;
} vp4d_simulate_desc;

/**
 * What a simulation measured (`vp4d_simulation_get_info`): the figures of
 * `vp4d simulate --json` (its field names are these).
 */
typedef struct {
  /**
   * `sizeof(vp4d_simulation_info)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * `VP4D_SIMULATE_*`.
   */
  uint32_t mode;
  /**
   * `VP4D_PREDICTOR_*` (receding; the desc's value offline).
   */
  uint32_t predictor;
  /**
   * Flown trajectories (the world's drones).
   */
  uint32_t drones;
  /**
   * Steps of the world.
   */
  uint32_t steps;
  /**
   * Receding ticks (0 offline).
   */
  uint32_t ticks;
  /**
   * Drones in at least one inter-drone conflict, on the true actors.
   */
  uint32_t collisions;
  /**
   * Conflicting (drone pair, step) events.
   */
  uint32_t conflict_events;
  /**
   * (drone, instant) pairs at 20 Hz along the flown segments closer to a
   * true actor than the two safety radii.
   */
  uint32_t actor_safety_violations;
  /**
   * The same at the steps only.
   */
  uint32_t actor_safety_violations_at_steps;
  /**
   * (drone pair, instant) pairs at 20 Hz closer than their safety radii.
   */
  uint32_t drone_separation_violations;
  /**
   * Ticks whose budget ran out before every drone was planned.
   */
  uint32_t budget_exhausted_ticks;
  /**
   * Ticks that found no feasible plan (every drone held its pose).
   */
  uint32_t failed_ticks;
  /**
   * Next segments the safety filter replaced, summed over the ticks.
   */
  uint32_t safety_filtered_segments;
  /**
   * Drone plans that came from a fallback, summed over the ticks.
   */
  uint32_t fallback_plans;
  /**
   * 1 offline: `planned_mean_view_reward` is the plan's score on the
   * script; 0 receding.
   */
  uint32_t has_planned;
  /**
   * The seed.
   */
  uint64_t seed;
  /**
   * The deviation, metres.
   */
  double deviation;
  /**
   * Mean over steps of the view reward on the true actors.
   */
  double realized_mean_view_reward;
  /**
   * The same divided by the number of drones.
   */
  double realized_mean_view_reward_per_drone;
  /**
   * Offline: the plan's mean view reward on the script (0 receding).
   */
  double planned_mean_view_reward;
  /**
   * Nearest-rank median of the ticks' wall times, milliseconds (0 offline).
   */
  double tick_ms_p50;
  /**
   * Nearest-rank 99th percentile of the same.
   */
  double tick_ms_p99;
  /**
   * The longest tick.
   */
  double tick_ms_max;
  /**
   * Views rendered, summed over the ticks.
   */
  uint64_t views_rendered;
  /**
   * Wall time of the whole run, seconds.
   */
  double wall_seconds;
} vp4d_simulation_info;

/**
 * Options of `vp4d_plan_smooth`; fill with `vp4d_smooth_desc_init`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_smooth_desc)`.
   */
  uint32_t struct_size;
  /**
   * 0 (default): a smoothing that fails its clearance check after the
   * fallbacks returns VP4D_STATUS_INFEASIBLE and no handle; 1: it
   * returns OK, `vp4d_smooth_info.clear` is 0 and `violations` counts
   * the failed checks (`vp4d_smooth_get_violation` lists the first 10,000).
   */
  uint32_t allow_violations;
  /**
   * 1 (default): shorten segments with slack after stretching, to catch
   * up with the plan's clock; 0: stretch only.
   */
  uint32_t catch_up;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Speed limit for every drone, m/s; 0 (default): each drone's own.
   */
  double max_speed;
  /**
   * Acceleration limit for every drone, m/s^2; 0: each drone's own.
   */
  double max_acceleration;
  /**
   * Yaw-rate limit for every drone, rad/s; 0: each drone's own.
   */
  double max_yaw_rate;
  /**
   * Spacing of the clearance checks, seconds, within [1e-4, 1]
   * (default 0.05).
   */
  double check_interval;
  /**
   * Rate of `vp4d_smooth_get_samples`, Hz, within (0, 1000] (default 20); a
   * rate that would give a drone more than 50,000,000 samples is refused
   * by `vp4d_plan_smooth`.
   */
  double sample_rate;
} vp4d_smooth_desc;

/**
 * What a smoothing did, from `vp4d_smooth_get_info`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_smooth_info)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * Trajectories (one per plan drone).
   */
  uint32_t drones;
  /**
   * Segments (plan steps - 1).
   */
  uint32_t segments;
  /**
   * Segments whose duration differs from the plan's step.
   */
  uint32_t retimed_segments;
  /**
   * Segments flown straight because the smooth curve broke clearance.
   */
  uint32_t fallback_segments;
  /**
   * 1: every clearance check passed.
   */
  uint32_t clear;
  /**
   * Failed clearance checks (0 unless `allow_violations`; one sample can
   * fail several, e.g. two actors).
   */
  uint64_t violations;
  /**
   * End of the smoothed trajectories, seconds.
   */
  double duration;
  /**
   * End of the plan, seconds ((steps - 1) x step).
   */
  double plan_duration;
  /**
   * Largest lag of a step pose behind its step time, seconds.
   */
  double max_lag;
  /**
   * Smoothing time, seconds (ABI 1 had milliseconds in `millis`).
   */
  double wall_seconds;
  /**
   * The sample rate of `vp4d_smooth_get_samples`, Hz.
   */
  double sample_rate;
} vp4d_smooth_info;

/**
 * One sample of a smoothed trajectory (native frame: metres, radians,
 * yaw 0 along +x counter-clockwise and unwrapped, pitch below the horizon).
 */
typedef struct {
  /**
   * Seconds since the start.
   */
  double t;
  /**
   * Metres.
   */
  double x;
  /**
   * Metres.
   */
  double y;
  /**
   * Metres.
   */
  double z;
  /**
   * Radians.
   */
  double yaw;
  /**
   * Radians below the horizon.
   */
  double pitch;
  /**
   * m/s.
   */
  double vx;
  /**
   * m/s.
   */
  double vy;
  /**
   * m/s.
   */
  double vz;
  /**
   * m/s^2.
   */
  double ax;
  /**
   * m/s^2.
   */
  double ay;
  /**
   * m/s^2.
   */
  double az;
  /**
   * rad/s.
   */
  double yaw_rate;
} vp4d_sample;

/**
 * One failed clearance check, from `vp4d_smooth_get_violation`.
 */
typedef struct {
  /**
   * `sizeof(vp4d_violation)`, set by the caller.
   */
  uint32_t struct_size;
  /**
   * The trajectory (drone) that failed.
   */
  uint32_t drone;
  /**
   * `VP4D_VIOLATION_*`.
   */
  uint32_t kind;
  /**
   * The actor or other drone; 0 for the map and the set.
   */
  uint32_t other;
  /**
   * Seconds since the start.
   */
  double time;
  /**
   * Distance, metres (negative: inside a height-map box).
   */
  double distance;
  /**
   * The distance needed, metres.
   */
  double required;
  /**
   * Where the drone was, metres.
   */
  double x;
  /**
   * Metres.
   */
  double y;
  /**
   * Metres.
   */
  double z;
} vp4d_violation;

/**
 * An actor for `vp4d_world_builder_add_actor`; fill with
 * `vp4d_actor_desc_init`, then set the shape and the poses.
 */
typedef struct {
  /**
   * `sizeof(vp4d_actor_desc)`.
   */
  uint32_t struct_size;
  /**
   * `VP4D_SHAPE_BOX` (default) or `VP4D_SHAPE_CYLINDER`.
   */
  uint32_t shape;
  /**
   * Cylinder: number of sides, at least 3 (default 8).
   */
  uint32_t sides;
  /**
   * Box: `VP4D_BOX_FACES_SIDES` (default) or `VP4D_BOX_FACES_TRIANGLES`.
   */
  uint32_t box_faces;
  /**
   * Box length along the actor's heading, metres (box only; default 0.5).
   */
  double length;
  /**
   * Box width, metres (box only; default 0.6).
   */
  double width;
  /**
   * Cylinder circumradius, metres (cylinder only; default 0.35).
   */
  double radius;
  /**
   * Height, metres (default 1.8).
   */
  double height;
  /**
   * Radius drones keep clear of, metres (default 0).
   */
  double safety_radius;
  /**
   * `steps` ground poses (x, y, yaw), one per step of the world's horizon.
   */
  const vp4d_pose2 *poses;
  /**
   * Number of poses.
   */
  size_t steps;
  /**
   * NUL-terminated UTF-8 display name; NULL (default): `actor<index>`.
   */
  const char *name;
} vp4d_actor_desc;

/**
 * A drone for `vp4d_world_builder_add_drone` (and from
 * `vp4d_world_get_drone`); fill with `vp4d_drone_desc_init`, then set the
 * start and the camera.
 */
typedef struct {
  /**
   * `sizeof(vp4d_drone_desc)`; from `vp4d_world_get_drone`, the bytes
   * vp4d filled.
   */
  uint32_t struct_size;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * Pose at t = 0 (default the origin, yaw 0).
   */
  vp4d_pose start;
  /**
   * The camera (no default: width, height and focal length must be set).
   */
  vp4d_camera camera;
  /**
   * Mount tilt from straight down, radians in [0, pi]; pi/2 = the
   * horizon (default 0).
   */
  double tilt;
  /**
   * Speed limit, m/s, >= 0 (default 2).
   */
  double max_speed;
  /**
   * Yaw-rate limit, rad/s, >= 0 (default 0.8).
   */
  double max_yaw_rate;
  /**
   * Acceleration limit, m/s^2, > 0 (default 3).
   */
  double max_acceleration;
  /**
   * Radius kept clear of the set, actors and other drones, metres
   * (default 0.5).
   */
  double safety_radius;
  /**
   * Yaw-acceleration limit, rad/s^2, > 0 (default 2): with
   * `max_yaw_rate`, how fast the dynamic lattice turns.
   */
  double max_yaw_acceleration;
} vp4d_drone_desc;

/**
 * Where a world starts (`vp4d_world_builder_new`); fill with
 * `vp4d_world_builder_desc_init`, then set the map and the horizon.
 */
typedef struct {
  /**
   * `sizeof(vp4d_world_builder_desc)`.
   */
  uint32_t struct_size;
  /**
   * Height-map cells along x, at least 1 (no default).
   */
  uint32_t map_nx;
  /**
   * Height-map cells along y, at least 1 (no default).
   */
  uint32_t map_ny;
  /**
   * Steps of the horizon, at least 1 (no default).
   */
  uint32_t steps;
  /**
   * `map_nx * map_ny` heights, x-major (`heights[i * map_ny + j]` is
   * cell (x = i, y = j)), metres, copied during the call; NULL (default):
   * a flat map, every height 0.
   */
  const double *heights;
  /**
   * Cell side, metres, > 0 (default 1).
   */
  double cell_size;
  /**
   * x of the corner of cell (0, 0), metres (default 0).
   */
  double origin_x;
  /**
   * y of the corner of cell (0, 0), metres (default 0).
   */
  double origin_y;
  /**
   * Step duration, seconds, > 0 (default 1).
   */
  double step_seconds;
} vp4d_world_builder_desc;

/**
 * Counts and sizes of a world.
 */
typedef struct {
  /**
   * Set to `sizeof(vp4d_world_info)` by the caller; vp4d writes the
   * number of bytes it filled.
   */
  uint32_t struct_size;
  /**
   * Number of actors.
   */
  uint32_t actors;
  /**
   * Coverage faces over all actors.
   */
  uint32_t faces;
  /**
   * Number of drones.
   */
  uint32_t drones;
  /**
   * Horizon in steps.
   */
  uint32_t steps;
  /**
   * Height-map cells along x.
   */
  uint32_t map_nx;
  /**
   * Height-map cells along y.
   */
  uint32_t map_ny;
  /**
   * Set triangles over all set meshes (0 on height-map worlds; at most
   * `VP4D_MAX_SET_TRIANGLES`). Reserved (0) in earlier versions.
   */
  uint32_t set_triangles;
  /**
   * Cell side, metres.
   */
  double cell_size;
  /**
   * Step duration, seconds.
   */
  double step_seconds;
} vp4d_world_info;

/**
 * A mesh actor for `vp4d_world_builder_add_mesh_actor`; fill with
 * `vp4d_mesh_actor_desc_init`, then set the geometry and the poses. Every
 * array is read during the call only (the builder copies it).
 */
typedef struct {
  /**
   * `sizeof(vp4d_mesh_actor_desc)`.
   */
  uint32_t struct_size;
  /**
   * Reserved, 0.
   */
  uint32_t reserved;
  /**
   * `3 * vertex_count` doubles: x, y, z of each vertex in the actor's
   * local frame (metres; x forward, y left, z up, base on z = 0 at the
   * pose's point).
   */
  const double *vertices;
  /**
   * Number of vertices.
   */
  size_t vertex_count;
  /**
   * `3 * triangle_count` vertex indices; triangles wind counter-clockwise
   * seen from outside.
   */
  const uint32_t *indices;
  /**
   * Number of triangles, 1 to `VP4D_MAX_MESH_ACTOR_TRIANGLES`.
   */
  size_t triangle_count;
  /**
   * NULL: every triangle is its own coverage face. Else `triangle_count`
   * face ids, one per triangle: the triangles with id f make face f, so
   * the ids must be 0 .. F-1 with every one used (face f's triangles in
   * index order).
   */
  const uint32_t *face_ids;
  /**
   * `steps` ground poses (x, y, yaw): the mesh turned by yaw about z,
   * its base on the ground. NULL when `placements` is given.
   */
  const vp4d_pose2 *poses;
  /**
   * `7 * steps` doubles: a full rigid placement of the local frame per
   * step, x, y, z (translation, metres), qx, qy, qz, qw (a unit
   * quaternion, scalar last as in glTF; normalised when its norm is
   * within 1e-3 of 1). Planning uses each placement's ground pose (its
   * origin's x, y and the heading of its local +x). NULL when `poses`
   * is given.
   */
  const double *placements;
  /**
   * Number of steps of `poses` or `placements`: the world's horizon.
   */
  size_t steps;
  /**
   * Radius drones keep clear of, metres.
   */
  double safety_radius;
  /**
   * NUL-terminated UTF-8 display name; NULL: `actor<index>`.
   */
  const char *name;
  /**
   * NULL: a rigid mesh (`vertices`). Else a mesh the host deformed (a
   * skinned or morphing character): `3 * vertex_count * steps` doubles,
   * the `vertex_count` vertices of step 0 in the local frame (placed by
   * that step's pose or placement), then step 1's, and so on; `vertices`
   * must then be NULL. The same triangles and faces at every step; each
   * step's face areas are its own. Since 0.5.0.
   */
  const double *frames;
  /**
   * NULL, or `face_count` NUL-terminated UTF-8 names, one per face in
   * face id order (a character's body parts); needs `face_ids`, or one
   * name per triangle without them. Only with `frames`. Since 0.5.0.
   */
  const char *const *face_names;
  /**
   * Number of `face_names`.
   */
  size_t face_count;
} vp4d_mesh_actor_desc;

/**
 * Success.
 */
#define VP4D_STATUS_OK 0

/**
 * A required pointer argument was NULL.
 */
#define VP4D_STATUS_NULL_ARGUMENT 1

/**
 * An argument is out of its domain; the message names it.
 */
#define VP4D_STATUS_INVALID_ARGUMENT 2

/**
 * A file or text could not be parsed.
 */
#define VP4D_STATUS_PARSE 3

/**
 * A file could not be read or written.
 */
#define VP4D_STATUS_IO 4

/**
 * An output buffer is too small; the required length was written.
 */
#define VP4D_STATUS_BUFFER_TOO_SMALL 5

/**
 * An index (a drone, an actor, a step, a group) is out of range.
 */
#define VP4D_STATUS_OUT_OF_RANGE 6

/**
 * No valid plan exists.
 */
#define VP4D_STATUS_INFEASIBLE 7

/**
 * Valid, but not available in this build (e.g. a GPU backend).
 */
#define VP4D_STATUS_UNSUPPORTED 8

/**
 * Cancelled by the caller's callback.
 */
#define VP4D_STATUS_CANCELLED 9

/**
 * Not an error: the work is not finished yet.
 */
#define VP4D_STATUS_IN_PROGRESS 10

/**
 * A bug inside vp4d was caught at the boundary; the message has details.
 */
#define VP4D_STATUS_PANIC 11

/**
 * The work would need more memory than the budget
 * (`vp4d_set_memory_budget`) allows; the message names the field that
 * drives the estimate, the estimate and the budget. Nothing was allocated.
 * (ABI 1 returned OUT_OF_RANGE for this.)
 */
#define VP4D_STATUS_TOO_LARGE 12

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

/**
 * Loads an image model into `*out`: `path` is a COLMAP sparse model
 * directory (text or binary, detected; binary when both are there; the
 * images taken in capture order: by name, then id) or a `.csv` file of
 * poses. `path` is a NUL-terminated UTF-8 path, read during the call only.
 * Returns IO for a missing file or a directory without a model (the
 * message says what it looked for), PARSE for malformed files,
 * INVALID_ARGUMENT for values out of their domain (a non-unit quaternion,
 * a track naming an unknown image), UNSUPPORTED for camera models without
 * a pinhole part. On success `*out` owns a new model: free it with
 * `vp4d_image_model_free`; on failure `*out` is untouched. Blocks the
 * calling thread while it reads; thread-safe: any thread may load models.
 */
vp4d_status vp4d_image_model_load(const char *path, vp4d_image_model **out);

/**
 * Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
 * rest is written on success) with the model's counts and source.
 * Thread-safe on a shared model.
 */
vp4d_status vp4d_image_model_get_info(const vp4d_image_model *model, vp4d_image_model_info *info);

/**
 * Frees a model. NULL is a no-op. No other call may use it during or
 * after this call; groupings made from it stay valid (they hold their own
 * copies of the image ids).
 */
void vp4d_image_model_free(vp4d_image_model *model);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: shared-points, seed 0, the ground plane fitted to the tie
 * points, and neither `size` nor `clusters` set (`vp4d_cluster_run`
 * needs exactly one of them). Thread-safe.
 */
vp4d_status vp4d_cluster_desc_init(vp4d_cluster_desc *desc);

/**
 * Groups the images of `model` by `desc->method` into `*out` (owned by
 * the caller, free with `vp4d_grouping_free`). `desc` must not be NULL
 * (exactly one of `size` and `clusters` is needed); it is read during the
 * call only. Returns INVALID_ARGUMENT, naming the field and its value, for
 * a bad desc (an unknown method, both or neither of `size` and
 * `clusters`, either above the model's image count, a ground plane that
 * is not finite or has a zero normal) and for a model the method cannot
 * group (shared-points without tie points; ray-ground without tie points
 * to fit a ground plane to and none given; more than 10,000 images). On failure
 * `*out` is untouched. Deterministic for a given model, desc and seed.
 * Blocks the calling thread (K-medoids: milliseconds for hundreds of
 * images, seconds or more for thousands; the shared-point counts take
 * images^2 x 4 bytes of memory) and uses only that thread; thread-safe on
 * a shared model, which the result does not depend on afterwards.
 */
vp4d_status vp4d_cluster_run(const vp4d_image_model *model, const vp4d_cluster_desc *desc, vp4d_grouping **out);

/**
 * Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
 * rest is written on success) with the grouping's counts and quality
 * measures. Thread-safe on a shared grouping.
 */
vp4d_status vp4d_grouping_get_info(const vp4d_grouping *grouping, vp4d_grouping_info *info);

/**
 * The image ids (COLMAP image ids; for CSV input the 0-based row
 * numbers) of group `index` (0 <= index < `vp4d_grouping_info.groups`),
 * in capture order, into `ids` (caller-owned, capacity `cap`;
 * NULL when `cap` is 0); `*len` = the group's size; BUFFER_TOO_SMALL if
 * `cap` is less (call with `cap` 0 to ask for the length). OUT_OF_RANGE,
 * with `*len` untouched, for a group the grouping does not have.
 * Thread-safe on a shared grouping.
 */
vp4d_status vp4d_grouping_get_group(const vp4d_grouping *grouping, uint32_t index, uint32_t *ids, size_t cap, size_t *len);

/**
 * The image ids of the groups' medoids, one per group in group order
 * (medoid `i` is in group `i`), into `ids` (caller-owned, capacity `cap`;
 * NULL when `cap` is 0); `*len` = their number; BUFFER_TOO_SMALL if `cap`
 * is less. A method without medoids (sequence, grid;
 * `vp4d_grouping_info.has_medoids` 0) is not an error: OK with `*len` 0.
 * Thread-safe on a shared grouping.
 */
vp4d_status vp4d_grouping_get_medoids(const vp4d_grouping *grouping, uint32_t *ids, size_t cap, size_t *len);

/**
 * Frees a grouping. NULL is a no-op. No other call may use it during or
 * after this call.
 */
void vp4d_grouping_free(vp4d_grouping *grouping);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: auto backend, caller's thread, world scale. Thread-safe.
 */
vp4d_status vp4d_coverage_desc_init(vp4d_coverage_desc *desc);

/**
 * Prepares `world` for queries into `*out` (owned by the caller, free
 * with `vp4d_coverage_free`). `desc` may be NULL for the defaults; it is
 * read during the call only. The engine keeps its own copy of what it
 * needs: the world may be freed first. Thread-safe on a shared world.
 */
vp4d_status vp4d_coverage_new(const vp4d_world *world, const vp4d_coverage_desc *desc, vp4d_coverage **out);

/**
 * Copies into `(buf, cap)` what answers the engine's queries, as text: `cpu`,
 * or `gpu: <adapter> (<type>, <api>)`, e.g. `gpu: llvmpipe (LLVM 15.0.6,
 * 256 bits) (Cpu, Vulkan)`. `*len` receives the size needed including the
 * NUL; BUFFER_TOO_SMALL when `cap` is less. `buf` is caller-owned (NULL
 * when `cap` is 0). Thread-safe.
 */
vp4d_status vp4d_coverage_get_backend_name(const vp4d_coverage *engine, char *buf, size_t cap, size_t *len);

/**
 * Frees an engine. NULL is a no-op. No other call may use the engine
 * during or after this call.
 */
void vp4d_coverage_free(vp4d_coverage *engine);

/**
 * The faces that drone `drone`'s camera sees at `*pose` (native
 * conventions) at step `t`: one record per face with pixels > 0, in
 * (actor, face) order, into `out` (caller-owned, capacity `cap`; NULL when
 * `cap` is 0). `*len` receives the number of records; BUFFER_TOO_SMALL
 * when `cap` is less (nothing written), OUT_OF_RANGE for a drone or a step
 * the world lacks. On any other failure `*len` is left untouched.
 * Thread-safe on a shared engine.
 */
vp4d_status vp4d_coverage_query(const vp4d_coverage *engine, uint32_t drone, uint32_t t, const vp4d_pose *pose, vp4d_face_coverage *out, size_t cap, size_t *len);

/**
 * Many poses of one drone at once (`poses[i]` at step `steps[i]`, `n`
 * queries; both arrays may be NULL when `n` is 0), in parallel on the
 * engine's threads. Writes into `pixels` (caller-owned, capacity `cap`
 * doubles; NULL when `cap` is 0) the full-resolution pixel count of every
 * face for every query: `pixels[i * faces + g]` for global face `g` (faces
 * of actor 0 first; see `vp4d_world_info.faces`); `*len` = `n * faces`,
 * reported once the drone index, the steps and the pointers are checked
 * (OUT_OF_RANGE names a drone or `steps[i]` the world lacks;
 * BUFFER_TOO_SMALL before any rendering when `cap` is less). Thread-safe
 * on a shared engine.
 */
vp4d_status vp4d_coverage_query_batch(const vp4d_coverage *engine, uint32_t drone, const vp4d_pose *poses, const uint32_t *steps, size_t n, double *pixels, size_t cap, size_t *len);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: CSV of every
 * drone at 20 Hz, the world's geo origin, the format's altitude
 * reference. Thread-safe.
 */
vp4d_status vp4d_export_desc_init(vp4d_export_desc *desc);

/**
 * Writes `smooth` (made from `world`'s plan) as `desc` asks (NULL: the
 * defaults) into `out` (caller-owned, `cap` bytes; NULL when `cap` is 0):
 * the bytes of the file `vp4d export --format ...` writes, without a NUL
 * (text formats are UTF-8; `.glb` and `.kmz` are binary). `*len` = bytes
 * needed; BUFFER_TOO_SMALL when `cap` is less. The file is made on each
 * call, so a length query costs one export: a caller that knows a bound
 * passes a buffer that large at once.
 *
 * The one-drone formats (QGC, Litchi, WPML) write one trajectory:
 * `desc->drone`, or the only one. The JSON's `smoothing` is the
 * smoothing's report (the CLI adds the plans' scores, which need a
 * coverage engine). INVALID_ARGUMENT (naming the desc field) for a bad
 * code, a rate out of range, a format that needs a geo origin without
 * one, an altitude reference the format cannot state, `with_scene` for a
 * format without a scene, a drone the smoothing does not have; TOO_LARGE
 * past what a `.glb` or `.kmz` holds (4 GiB). Blocks the calling thread
 * (milliseconds for a 4-drone, 20-step plan at 20 Hz); thread-safe on a
 * shared world and smoothing.
 */
vp4d_status vp4d_smooth_export(const vp4d_world *world, const vp4d_smooth *smooth, const vp4d_export_desc *desc, uint8_t *out, size_t cap, size_t *len);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: the file's planner and rounds, the world's bonuses and render
 * scale, the caller's thread only, no callback. Thread-safe.
 */
vp4d_status vp4d_plan_desc_init(vp4d_plan_desc *desc);

/**
 * Plans `world` into `*out` (owned by the caller, free with
 * `vp4d_plan_free`). `desc` may be NULL for the defaults; it is read
 * during the call only, and its `progress` callback is called only during
 * the call, on the calling thread, with `desc->user`. Returns CANCELLED
 * when the callback asked to stop, INFEASIBLE when a drone has no valid
 * trajectory. Blocks the calling thread; the world may be shared with
 * other threads meanwhile, and the plan does not depend on it afterwards.
 */
vp4d_status vp4d_plan_run(const vp4d_world *world, const vp4d_plan_desc *desc, vp4d_plan **out);

/**
 * Frees a plan. NULL is a no-op. No other call may use the plan during or
 * after this call.
 */
void vp4d_plan_free(vp4d_plan *plan);

/**
 * Trajectory `drone` as one pose per step (native conventions) into `out`
 * (caller-owned, capacity `cap`; NULL when `cap` is 0); `*len` = number of
 * steps; BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
 */
vp4d_status vp4d_plan_get_trajectory(const vp4d_plan *plan, uint32_t drone, vp4d_pose *out, size_t cap, size_t *len);

/**
 * The camera's pitch at every step of trajectory `drone` (radians below
 * the horizon, in [-pi/2, pi/2]; the mount's tilt is pi/2 - pitch), the
 * companion of `vp4d_plan_get_trajectory`'s poses, into `out` (caller-owned,
 * capacity `cap` doubles; NULL when `cap` is 0); `*len` = number of steps;
 * BUFFER_TOO_SMALL if `cap` is less. These are the `pitch` values that
 * `vp4d_plan_to_json` writes, so a host need not parse the JSON for them.
 * Thread-safe on a shared plan.
 */
vp4d_status vp4d_plan_get_trajectory_pitch(const vp4d_plan *plan, uint32_t drone, double *out, size_t cap, size_t *len);

/**
 * The view reward at every step into `out` (caller-owned, capacity `cap`
 * doubles; NULL when `cap` is 0); `*len` = number of steps;
 * BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
 */
vp4d_status vp4d_plan_get_view_rewards(const vp4d_plan *plan, double *out, size_t cap, size_t *len);

/**
 * Fills `*summary` (caller-owned; the caller sets `summary->struct_size`,
 * the rest is written on success). Thread-safe on a shared plan.
 */
vp4d_status vp4d_plan_get_summary(const vp4d_plan *plan, vp4d_plan_summary *summary);

/**
 * The plan as JSON (schema `vp4d-plan/1`, as `vp4d plan --json` writes),
 * NUL-terminated, into `buf` (caller-owned, `cap` bytes; NULL when `cap`
 * is 0); `*len` = bytes needed including the NUL; BUFFER_TOO_SMALL if
 * `cap` is less. Thread-safe on a shared plan.
 */
vp4d_status vp4d_plan_to_json(const vp4d_plan *plan, char *buf, size_t cap, size_t *len);

/**
 * Scores given trajectories: `poses` holds `drones * steps` poses,
 * drone-major (`poses[d * steps + t]`, every world drone, every step),
 * filmed with the world's cameras; read during the call only. Fills
 * `*summary` (caller-owned, `struct_size` set by the caller; its
 * `wall_seconds` is 0) and, when `rewards` is not NULL, the per-step view
 * reward (`steps` doubles into the caller's `rewards_cap`;
 * BUFFER_TOO_SMALL when that is less). Thread-safe on a shared world.
 */
vp4d_status vp4d_evaluate(const vp4d_world *world, const vp4d_pose *poses, size_t count, double *rewards, size_t rewards_cap, vp4d_plan_summary *summary);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: drone 0, the drone's camera and radius, no poses, no pitch.
 * Thread-safe.
 */
vp4d_status vp4d_trajectory_desc_init(vp4d_trajectory_desc *desc);

/**
 * Scores trajectories each flown with its own camera and gimbal pitch
 * (`count` descriptors at `trajectories`, read during the call only; any
 * number of them, in any order of drones; their stride is the first one's
 * `struct_size`, which every one must repeat). Fills `*summary` (caller-owned,
 * `struct_size` set by the caller; its `wall_seconds` is 0) and, when
 * `rewards` is not NULL, the per-step view reward (`steps` doubles into
 * the caller's `rewards_cap`; BUFFER_TOO_SMALL when that is less).
 * INVALID_ARGUMENT names the trajectory and field of a bad value (NaN,
 * wrong length, a pitch outside [-pi/2, pi/2], a drone index without a
 * camera). Thread-safe on a shared world.
 */
vp4d_status vp4d_evaluate_trajectories(const vp4d_world *world, const vp4d_trajectory_desc *trajectories, size_t count, double *rewards, size_t rewards_cap, vp4d_plan_summary *summary);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: 10 steps, the view search, 100 ms, the CPU at render scale
 * 0.1, the calling thread only, exact reuse, the script predictor, keep-out
 * at 3 sigmas, the safety filter on. Thread-safe.
 */
vp4d_status vp4d_replanner_desc_init(vp4d_replanner_desc *desc);

/**
 * A replanner for `world`'s set, drones and actors into `*out` (owned by
 * the caller, free with `vp4d_replanner_free`). `desc` may be NULL for
 * the defaults; it is read during the call only. The replanner keeps its
 * own copy of the world: the world may be freed first. Thread-safe on a
 * shared world; the replanner then needs exclusive access.
 */
vp4d_status vp4d_replanner_new(const vp4d_world *world, const vp4d_replanner_desc *desc, vp4d_replanner **out);

/**
 * Starts a tick at `time` (seconds on the world's clock, after the last
 * observation's): `drone_count` drone poses at `drones` (every drone, in
 * order, where it actually is) and `actor_count` actor ground poses at
 * `actors`, which are either every actor's pose now (`actor_count` = the
 * world's actors; the replanner's predictor predicts, `desc.predictor`) or
 * every actor's predicted poses at `time` and
 * the `horizon - 1` steps after it, actor-major (`actors[a * horizon +
 * k]`; `actor_count` = actors x horizon). Each drone's velocity is taken
 * to be the last plan's where the drone is where that plan has it, else
 * rest (`vp4d_replanner_observe_with_velocities` gives it). Everything is copied. A tick
 * in progress is abandoned. On failure (NaN, wrong counts, time not after
 * the last observation, a drone off the map or in an obstacle, an actor
 * off the map) the message names the field, and the replanner is as it
 * was (its last plan stays). Needs exclusive access.
 */
vp4d_status vp4d_replanner_observe(vp4d_replanner *replanner, double time, const vp4d_pose *drones, size_t drone_count, const vp4d_pose2 *actors, size_t actor_count);

/**
 * `vp4d_replanner_observe` with each drone's horizontal velocity now
 * (m/s): `velocity_count` = the drones, in order (0: as
 * `vp4d_replanner_observe`). The replanner plans from position and
 * velocity, so consecutive commands join into one flight within the
 * limits. Same rules otherwise.
 */
vp4d_status vp4d_replanner_observe_with_velocities(vp4d_replanner *replanner, double time, const vp4d_pose *drones, size_t drone_count, const vp4d_vec2 *velocities, size_t velocity_count, const vp4d_pose2 *actors, size_t actor_count);

/**
 * Does up to `max_work` units of the observed tick's work (a unit is one
 * drone's plan; the coordinated planners do all in one) and sets `*done`
 * (1 when the plan is ready, else 0). Returns `VP4D_STATUS_IN_PROGRESS`
 * (not an error) while work remains, OK when the plan is ready. The
 * tick's budget counts from its first call. INVALID_ARGUMENT without an
 * observed tick. Needs exclusive access.
 */
vp4d_status vp4d_replanner_step(vp4d_replanner *replanner, uint32_t max_work, uint32_t *done);

/**
 * Finishes the observed tick in one call, within `budget_ms`
 * milliseconds counted from this call (0: the replanner's budget).
 * INVALID_ARGUMENT without an observed tick. Needs exclusive access.
 */
vp4d_status vp4d_replanner_tick(vp4d_replanner *replanner, double budget_ms);

/**
 * Copies drone `drone`'s plan of the last finished tick, one pose per
 * step (`horizon` poses at `time + k * step`; pose 1 is the next pose to
 * fly), into `out` (caller-owned, capacity `cap`; NULL when `cap` is 0);
 * `*len` = the horizon; BUFFER_TOO_SMALL when `cap` is less,
 * OUT_OF_RANGE for a drone the world lacks, INVALID_ARGUMENT before any
 * tick has finished. Needs exclusive access (like every replanner call).
 */
vp4d_status vp4d_replanner_get_plan(vp4d_replanner *replanner, uint32_t drone, vp4d_pose *out, size_t cap, size_t *len);

/**
 * Fills `*out` (caller-owned; the caller sets `out->struct_size`, the
 * rest is written on success) with drone `drone`'s command `tau` seconds
 * after the last finished tick's time: position, velocity, acceleration,
 * yaw and yaw rate along the planned flight (`0 <= tau <= (horizon - 1) *
 * step`; up to one step is what to fly until the next tick; on the
 * dynamic lattice within the drone's limits). OUT_OF_RANGE for a drone
 * the world lacks or a `tau` outside the plan, INVALID_ARGUMENT before any
 * tick has finished. Needs exclusive access (like every replanner call).
 */
vp4d_status vp4d_replanner_get_command(vp4d_replanner *replanner, uint32_t drone, double tau, vp4d_command *out);

/**
 * Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
 * rest is written on success) with what the last finished tick did.
 * Needs exclusive access (like every replanner call).
 */
vp4d_status vp4d_replanner_get_info(vp4d_replanner *replanner, vp4d_replanner_info *info);

/**
 * Frees a replanner. NULL is a no-op. No other call may use the
 * replanner during or after this call.
 */
void vp4d_replanner_free(vp4d_replanner *replanner);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults of `vp4d
 * simulate`: receding, the script predictor, a 10-step horizon, 100 ms
 * per tick, the safety filter, keep-outs of 3 sigmas up to 3 m, no
 * deviation, seed 0. Thread-safe.
 */
vp4d_status vp4d_simulate_desc_init(vp4d_simulate_desc *desc);

/**
 * Simulates `world` into `*out` (owned by the caller, free with
 * `vp4d_simulation_free`): its actors' trajectories are the script, the
 * true actors deviate from it as `desc` says, and the drones fly the plan
 * made once on the script (offline) or replan every step (receding); both
 * are scored on the true actors. This is `vp4d simulate`: with the same
 * settings and no tick budget its figures and JSON are the CLI's.
 *
 * `desc` may be NULL for the defaults (`vp4d_simulate_desc_init`).
 * `plan` may be NULL for the simulator's planner, the view search at
 * render scale 0.1; else it is read as `vp4d_plan_run` reads it (offline
 * runs exactly it; receding takes its planner, which must be sequential,
 * view search or a coordinated one, its coverage options, bonuses and
 * search settings), except that its render scale 0 means 0.1. Its
 * `progress` callback is called during the call only, on the calling
 * thread, with `plan->user`; returning 0 cancels (CANCELLED). Errors
 * name the field (`desc.*`, `plan.*`); a world without drones is
 * INVALID_ARGUMENT. Blocks the calling thread; the world may be shared
 * with other threads meanwhile, and the simulation does not depend on it
 * afterwards. Both descs are read during the call only.
 */
vp4d_status vp4d_simulate(const vp4d_world *world, const vp4d_simulate_desc *desc, const vp4d_plan_desc *plan, vp4d_simulation **out);

/**
 * Frees a simulation. NULL is a no-op. No other call may use it during or
 * after this call.
 */
void vp4d_simulation_free(vp4d_simulation *simulation);

/**
 * What the simulation measured into `*info` (caller-owned; the caller
 * sets `info->struct_size`; vp4d writes that many bytes at most).
 * Thread-safe on a shared simulation.
 */
vp4d_status vp4d_simulation_get_info(const vp4d_simulation *simulation, vp4d_simulation_info *info);

/**
 * The view reward on the true actors at every step (the JSON's
 * `realized_view_reward_per_step`) into `out` (caller-owned, capacity
 * `cap` doubles; NULL when `cap` is 0); `*len` = number of steps;
 * BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared simulation.
 */
vp4d_status vp4d_simulation_get_view_rewards(const vp4d_simulation *simulation, double *out, size_t cap, size_t *len);

/**
 * The simulation as JSON (schema `vp4d-simulation/1`, as `vp4d simulate
 * --json` writes it: the figures, every tick's record, the flown
 * trajectories and the true actors), NUL-terminated, into `buf`
 * (caller-owned, `cap` bytes; NULL when `cap` is 0); `*len` = bytes needed
 * including the NUL; BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a
 * shared simulation.
 */
vp4d_status vp4d_simulation_to_json(const vp4d_simulation *simulation, char *buf, size_t cap, size_t *len);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: each drone's own limits, clearance checks every 0.05 s,
 * samples at 20 Hz, catch-up on, violations refused. Thread-safe.
 */
vp4d_status vp4d_smooth_desc_init(vp4d_smooth_desc *desc);

/**
 * Smooths `plan` (made on `world`: a plan of another world with as many
 * steps is not detected, and is checked against this world's set and
 * actors) into `*out` (owned by the caller, free
 * with `vp4d_smooth_free`): per drone a minimum-jerk trajectory through
 * the step poses within the drones' limits, re-timed fleet-wide where a
 * limit would be broken, checked for clearance every
 * `desc->check_interval` seconds (see the Rust docs of `flight::smooth`).
 * `desc` may be NULL for the defaults; it is read during the call only.
 * Returns INFEASIBLE, with the first violation in the error message, when
 * the clearance check fails after the fallbacks and
 * `desc->allow_violations` is 0; INVALID_ARGUMENT for a bad option or a
 * limit that is not positive (a drone the world does not have, such as a
 * formation's, needs `max_speed` and `max_yaw_rate`). Blocks the calling
 * thread (milliseconds for a 4-drone, 20-step plan); thread-safe on a
 * shared world and plan, which the result does not depend on afterwards.
 */
vp4d_status vp4d_plan_smooth(const vp4d_world *world, const vp4d_plan *plan, const vp4d_smooth_desc *desc, vp4d_smooth **out);

/**
 * Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
 * rest is written on success) with what the smoothing did. Thread-safe on
 * a shared smoothing.
 */
vp4d_status vp4d_smooth_get_info(const vp4d_smooth *smooth, vp4d_smooth_info *info);

/**
 * Trajectory `drone`'s samples at `desc->sample_rate` from 0 to the end
 * (the end included, so the last interval may be shorter) into `out`
 * (caller-owned, capacity `cap`; NULL when `cap` is 0); `*len` = number
 * of samples; BUFFER_TOO_SMALL if `cap` is less (call with `cap` 0 to ask
 * for the length). OUT_OF_RANGE for a drone the plan does not have.
 * Thread-safe on a shared smoothing.
 */
vp4d_status vp4d_smooth_get_samples(const vp4d_smooth *smooth, uint32_t drone, vp4d_sample *out, size_t cap, size_t *len);

/**
 * The knot times (when each drone passes each step pose; shared by the
 * fleet), one per plan step, into `out` (caller-owned, capacity `cap`
 * doubles; NULL when `cap` is 0); `*len` = number of steps;
 * BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared smoothing.
 */
vp4d_status vp4d_smooth_get_knot_times(const vp4d_smooth *smooth, double *out, size_t cap, size_t *len);

/**
 * Fills `*violation` (caller-owned; the caller sets its `struct_size`)
 * with failed clearance check `index` (in time order; 0 <= index <
 * min(`vp4d_smooth_info.violations`, 10000): only the first 10,000 are
 * kept); OUT_OF_RANGE past the end. Thread-safe on a shared smoothing.
 */
vp4d_status vp4d_smooth_get_violation(const vp4d_smooth *smooth, uint64_t index, vp4d_violation *violation);

/**
 * Frees a smoothing. NULL is a no-op. No other call may use it during or
 * after this call.
 */
void vp4d_smooth_free(vp4d_smooth *smooth);

/**
 * The ABI version of the loaded library; compare with `VP4D_ABI_VERSION`.
 *
 * Thread-safe; never fails.
 */
uint32_t vp4d_abi_version(void);

/**
 * Sets the process-wide memory budget in bytes: a call whose work would
 * need more (a world, an engine, a planning run, a batch of queries, a
 * smoothing or a clustering run, estimated from its sizes before anything
 * is allocated) fails with `VP4D_STATUS_TOO_LARGE`, and its message
 * names the field that drives the estimate, the estimate and the budget.
 * 0 restores the default: the environment variable `VP4D_MEMORY_BUDGET`
 * (bytes, or a number with a K, M, G or T suffix) if set, else 4 GiB.
 *
 * INVALID_ARGUMENT for a budget under 1 MiB (other than 0). Thread-safe;
 * calls already running keep the budget they were checked against.
 */
vp4d_status vp4d_set_memory_budget(uint64_t bytes);

/**
 * The memory budget in force, in bytes (see `vp4d_set_memory_budget`).
 *
 * Thread-safe; never fails.
 */
uint64_t vp4d_get_memory_budget(void);

/**
 * The library version as a static NUL-terminated string ("0.5.0").
 *
 * The pointer is valid for the life of the process; do not free it. Thread-safe.
 */
const char *vp4d_version_string(void);

/**
 * A static NUL-terminated name for a status ("VP4D_STATUS_PARSE"), or
 * "VP4D_STATUS_UNKNOWN". Valid for the life of the process; do not free
 * it. Thread-safe.
 */
const char *vp4d_status_str(vp4d_status status);

/**
 * The message of the last failed call on this thread ("" after a success).
 *
 * Owned by vp4d, do not free; valid until the next vp4d call on this
 * thread (calls on other threads do not touch it). Hosts that hop threads
 * should use `vp4d_last_error_copy`. Never fails.
 */
const char *vp4d_last_error_message(void);

/**
 * Copies the last error message of this thread (NUL-terminated) into
 * `buf` (caller-owned, `cap` bytes; may be NULL when `cap` is 0). `*len`
 * receives the required size including the NUL; returns BUFFER_TOO_SMALL
 * when `cap` is less. Does not change the last error. Thread-safe: reads
 * the calling thread's message only.
 */
vp4d_status vp4d_last_error_copy(char *buf, size_t cap, size_t *len);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: a 0.5 x 0.6 x 1.8 m box with one face per side, no safety
 * radius, no poses, no name (the cylinder fields: 8 sides of radius
 * 0.35 m). Thread-safe.
 */
vp4d_status vp4d_actor_desc_init(vp4d_actor_desc *desc);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: at the origin, no camera (set one), tilt 0, 2 m/s, 0.8 rad/s,
 * 3 m/s^2, safety radius 0.5 m (the glTF importer's defaults). Thread-safe.
 */
vp4d_status vp4d_drone_desc_init(vp4d_drone_desc *desc);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: no map size and no horizon (set them), a flat map of 1 m
 * cells from the origin, steps of 1 s. Thread-safe.
 */
vp4d_status vp4d_world_builder_desc_init(vp4d_world_builder_desc *desc);

/**
 * Loads a scenario file (native YAML/JSON/TOML or GreedyPerspectives,
 * detected) into `*out`.
 *
 * `path` is a NUL-terminated UTF-8 path, read during the call only. On
 * success `*out` owns a new world: free it with `vp4d_world_free`. On
 * failure `*out` is untouched. Thread-safe: any thread may load worlds.
 */
vp4d_status vp4d_world_load(const char *path, vp4d_world **out);

/**
 * Loads a scenario from `len` bytes of UTF-8 text in `format`
 * (`VP4D_FORMAT_*`); `text` need not be NUL-terminated, is read during the
 * call only and must not be NULL (even when `len` is 0). Relative file
 * references (height maps) resolve against the current directory.
 * Ownership and threads as `vp4d_world_load`.
 */
vp4d_status vp4d_world_load_from_memory(const char *text, size_t len, uint32_t format, vp4d_world **out);

/**
 * `*count` = the start configurations in a GreedyPerspectives
 * `starts.csv` (`starts_csv`, a NUL-terminated UTF-8 path read during the
 * call only: rows `x,y,z,theta`, a header optional, one row per drone,
 * configuration after configuration) for `world`'s drones. IO or PARSE for
 * an unreadable or malformed file, INVALID_ARGUMENT for rows that are not
 * a whole number of configurations, each naming the file. Thread-safe on a
 * shared world.
 */
vp4d_status vp4d_world_start_configurations(const vp4d_world *world, const char *starts_csv, uint32_t *count);

/**
 * A new world, `world` with its drones starting at configuration `k` (from
 * 0) of the GreedyPerspectives `starts_csv` (as for
 * `vp4d_world_start_configurations`), into `*out` (free it with
 * `vp4d_world_free`; `*out` is untouched on failure). The copy plans as
 * the scenario file would with those starts (`vp4d reproduce table-3.2`'s
 * runs); `world` is unchanged. OUT_OF_RANGE for a `k` the file does not
 * have; INVALID_ARGUMENT for a start the world cannot take (off the map,
 * in an obstacle), naming the set, the drone and the CSV row. Thread-safe
 * on a shared world.
 */
vp4d_status vp4d_world_with_starts(const vp4d_world *world, const char *starts_csv, uint32_t k, vp4d_world **out);

/**
 * Frees a world. NULL is a no-op. No other call may use the world during
 * or after this call (engines and plans made from it stay valid: they
 * hold what they need).
 */
void vp4d_world_free(vp4d_world *world);

/**
 * Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
 * rest is written on success) with the world's counts. Thread-safe on a
 * shared world.
 */
vp4d_status vp4d_world_get_info(const vp4d_world *world, vp4d_world_info *info);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written on success) with drone `drone` of the world as
 * `vp4d_world_builder_add_drone` takes it: its start, its camera (image
 * size, focal length, principal point, and mount tilt, so that a host can
 * match its own camera's field of view and gimbal), its limits and its
 * safety radius. OUT_OF_RANGE for a drone the
 * world lacks. Thread-safe on a shared world.
 */
vp4d_status vp4d_world_get_drone(const vp4d_world *world, uint32_t drone, vp4d_drone_desc *desc);

/**
 * Starts a world from `*desc` (see `vp4d_world_builder_desc`; read during
 * the call only, the heights copied). On success `*out` owns the builder:
 * finish it with `vp4d_world_builder_build` and free it with
 * `vp4d_world_builder_free`. Thread-safe; the new builder then needs
 * exclusive access (one call at a time, from any thread).
 */
vp4d_status vp4d_world_builder_new(const vp4d_world_builder_desc *desc, vp4d_world_builder **out);

/**
 * Adds a box or cylinder actor (`desc`, see `vp4d_actor_desc`, with its
 * poses). Values are checked when the world is built. `desc`, its poses
 * and its name are copied, read during the call only. The builder needs
 * exclusive access.
 */
vp4d_status vp4d_world_builder_add_actor(vp4d_world_builder *builder, const vp4d_actor_desc *desc);

/**
 * Adds a drone. Values are checked when the world is built. `desc` is
 * copied, read during the call only. The builder needs exclusive access.
 */
vp4d_status vp4d_world_builder_add_drone(vp4d_world_builder *builder, const vp4d_drone_desc *desc);

/**
 * Adds a static triangle mesh of the set (an occluder for coverage and an
 * obstacle for planning, beside the height map): `vertex_count` vertices
 * at `vertices` (x, y, z each, world frame, metres, z up) and
 * `triangle_count` triangles at `indices` (three vertex indices each;
 * two-sided, so winding does not matter). `name` is a NUL-terminated
 * UTF-8 display name, or NULL for `mesh<k>`. Checked here: counts (at
 * least one triangle, at most `VP4D_MAX_SET_TRIANGLES` over all the
 * builder's meshes, refused before the arrays are read), finite vertices,
 * indices in range; the message names the array element and its value,
 * and the builder is unchanged on failure. The arrays are copied and read
 * during the call only. The builder needs exclusive access.
 */
vp4d_status vp4d_world_builder_add_mesh(vp4d_world_builder *builder, const char *name, const double *vertices, size_t vertex_count, const uint32_t *indices, size_t triangle_count);

/**
 * Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
 * rest is written, up to that many bytes) with the defaults: no geometry, no poses, safety radius 0, no name. Thread-safe.
 */
vp4d_status vp4d_mesh_actor_desc_init(vp4d_mesh_actor_desc *desc);

/**
 * Adds a mesh actor (`desc`, see `vp4d_mesh_actor_desc`): its triangles
 * in its local frame, optional face groups, and per step either a ground
 * pose or a full rigid placement (exactly one of `poses`, `placements`).
 * Checked here: counts (refused before the arrays are read), finite
 * vertices, indices in range, face ids, finite placements with unit
 * quaternions; the rest (degenerate triangles, the trajectory against the
 * map and the horizon) when the world is built. The message names the
 * field and the value, and the builder is unchanged on failure.
 * Everything is copied and read during the call only. The builder needs
 * exclusive access.
 */
vp4d_status vp4d_world_builder_add_mesh_actor(vp4d_world_builder *builder, const vp4d_mesh_actor_desc *desc);

/**
 * Validates everything and builds the world into `*out` (owned by the
 * caller, free with `vp4d_world_free`). The builder is used up either way
 * (free it afterwards); the message names the bad field on failure. The
 * builder needs exclusive access; the world is then shareable.
 */
vp4d_status vp4d_world_builder_build(vp4d_world_builder *builder, vp4d_world **out);

/**
 * Frees a builder (built or not). NULL is a no-op. No other call may use
 * the builder during or after this call.
 */
void vp4d_world_builder_free(vp4d_world_builder *builder);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* VP4D_H */
