//! Worlds: loading from files or memory, a builder for hosts that hold
//! their scene in memory, and counts.

use std::ffi::c_char;
use std::path::Path;

use glam::{DAffine3, DQuat, DVec2, DVec3};

use super::status::*;
use crate::scenario::{Format, Scenario};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, DeformingMesh, Drone, DronePose, HeightMap, MAX_MESH_TRIANGLES,
    MAX_SET_TRIANGLES, MotionLimits, Pose2, SetMesh, TimeGrid, TrajectoryExtend, World, WorldBuilder, check,
    placement_pose,
};

/// An immutable world (and the planner settings of its file). Opaque.
///
/// Safe to use from many threads at once through `const vp4d_world*`.
pub struct vp4d_world {
    pub(crate) scenario: Scenario,
}

/// A world under construction. Opaque; needs exclusive access.
pub struct vp4d_world_builder {
    inner: Option<WorldBuilder>,
    /// Set meshes added so far (for default names).
    meshes: usize,
    /// Set triangles added so far: a host adding mesh after mesh is refused
    /// once they pass `VP4D_MAX_SET_TRIANGLES`, before more is copied.
    set_triangles: usize,
}

/// Most set triangles a world may have over all its meshes
/// (`vp4d_world_builder_add_mesh`): 2^24.
pub const VP4D_MAX_SET_TRIANGLES: u32 = 16_777_216;
/// Most triangles of one mesh actor (`vp4d_world_builder_add_mesh_actor`): 2^20.
pub const VP4D_MAX_MESH_ACTOR_TRIANGLES: u32 = 1_048_576;
// cbindgen writes literals only: the limits are spelled out and kept equal here.
const _: () = assert!(
    VP4D_MAX_SET_TRIANGLES as usize == MAX_SET_TRIANGLES
        && VP4D_MAX_MESH_ACTOR_TRIANGLES as usize == MAX_MESH_TRIANGLES
);

/// Text formats for `vp4d_world_load_from_memory`.
pub const VP4D_FORMAT_YAML: u32 = 0;
/// JSON.
pub const VP4D_FORMAT_JSON: u32 = 1;
/// TOML.
pub const VP4D_FORMAT_TOML: u32 = 2;

/// Actor shapes for `vp4d_actor_desc.shape`.
pub const VP4D_SHAPE_BOX: u32 = 0;
/// A regular polygonal cylinder.
pub const VP4D_SHAPE_CYLINDER: u32 = 1;

/// A box actor's coverage faces (`vp4d_actor_desc.box_faces`): one per
/// side, 6 (the default).
pub const VP4D_BOX_FACES_SIDES: u32 = 0;
/// One per triangle of the sides' split, 12.
pub const VP4D_BOX_FACES_TRIANGLES: u32 = 1;

/// Counts and sizes of a world.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_world_info {
    /// Set to `sizeof(vp4d_world_info)` by the caller; vp4d writes the
    /// number of bytes it filled.
    pub struct_size: u32,
    /// Number of actors.
    pub actors: u32,
    /// Coverage faces over all actors.
    pub faces: u32,
    /// Number of drones.
    pub drones: u32,
    /// Horizon in steps.
    pub steps: u32,
    /// Height-map cells along x.
    pub map_nx: u32,
    /// Height-map cells along y.
    pub map_ny: u32,
    /// Set triangles over all set meshes (0 on height-map worlds; at most
    /// `VP4D_MAX_SET_TRIANGLES`). Reserved (0) in earlier versions.
    pub set_triangles: u32,
    /// Cell side, metres.
    pub cell_size: f64,
    /// Step duration, seconds.
    pub step_seconds: f64,
}

/// A drone or camera pose: metres, radians (yaw 0 along +x, counter-clockwise).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_pose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Altitude, metres.
    pub z: f64,
    /// Heading, radians.
    pub yaw: f64,
}

impl From<DronePose> for vp4d_pose {
    fn from(q: DronePose) -> vp4d_pose {
        vp4d_pose { x: q.x, y: q.y, z: q.z, yaw: q.yaw }
    }
}

/// An actor pose on the ground.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_pose2 {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading, radians.
    pub yaw: f64,
}

/// A pinhole camera's intrinsics (in `vp4d_drone_desc` and
/// `vp4d_trajectory_desc`): pixels, principal point from the top-left
/// corner of the image.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_camera {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Principal point x, pixels; `cx` = `cy` = 0 (default): the image centre.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
}

impl vp4d_camera {
    /// The principal point this camera states (`None`: the image centre).
    pub(crate) fn principal_point(&self) -> Option<DVec2> {
        (self.cx != 0.0 || self.cy != 0.0).then(|| DVec2::new(self.cx, self.cy))
    }
}

/// An actor for `vp4d_world_builder_add_actor`; fill with
/// `vp4d_actor_desc_init`, then set the shape and the poses.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_actor_desc {
    /// `sizeof(vp4d_actor_desc)`.
    pub struct_size: u32,
    /// `VP4D_SHAPE_BOX` (default) or `VP4D_SHAPE_CYLINDER`.
    pub shape: u32,
    /// Cylinder: number of sides, at least 3 (default 8).
    pub sides: u32,
    /// Box: `VP4D_BOX_FACES_SIDES` (default) or `VP4D_BOX_FACES_TRIANGLES`.
    pub box_faces: u32,
    /// Box length along the actor's heading, metres (box only; default 0.5).
    pub length: f64,
    /// Box width, metres (box only; default 0.6).
    pub width: f64,
    /// Cylinder circumradius, metres (cylinder only; default 0.35).
    pub radius: f64,
    /// Height, metres (default 1.8).
    pub height: f64,
    /// Radius drones keep clear of, metres (default 0).
    pub safety_radius: f64,
    /// `steps` ground poses (x, y, yaw), one per step of the world's horizon.
    pub poses: *const vp4d_pose2,
    /// Number of poses.
    pub steps: usize,
    /// NUL-terminated UTF-8 display name; NULL (default): `actor<index>`.
    pub name: *const c_char,
}

/// A drone for `vp4d_world_builder_add_drone` (and from
/// `vp4d_world_get_drone`); fill with `vp4d_drone_desc_init`, then set the
/// start and the camera.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_drone_desc {
    /// `sizeof(vp4d_drone_desc)`; from `vp4d_world_get_drone`, the bytes
    /// vp4d filled.
    pub struct_size: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Pose at t = 0 (default the origin, yaw 0).
    pub start: vp4d_pose,
    /// The camera (no default: width, height and focal length must be set).
    pub camera: vp4d_camera,
    /// Mount tilt from straight down, radians in [0, pi]; pi/2 = the
    /// horizon (default 0).
    pub tilt: f64,
    /// Speed limit, m/s, >= 0 (default 2).
    pub max_speed: f64,
    /// Yaw-rate limit, rad/s, >= 0 (default 0.8).
    pub max_yaw_rate: f64,
    /// Acceleration limit, m/s^2, > 0 (default 3).
    pub max_acceleration: f64,
    /// Radius kept clear of the set, actors and other drones, metres
    /// (default 0.5).
    pub safety_radius: f64,
    // Added in 0.3.0; a caller built against an older header passes the
    // shorter struct_size and gets the default.
    /// Yaw-acceleration limit, rad/s^2, > 0 (default 2): with
    /// `max_yaw_rate`, how fast the dynamic lattice turns.
    pub max_yaw_acceleration: f64,
}

/// `struct_size` of a `vp4d_drone_desc` from a header before 0.3.0 (without
/// `max_yaw_acceleration`).
pub const VP4D_DRONE_DESC_SIZE_V1: u32 = 112;

/// Where a world starts (`vp4d_world_builder_new`); fill with
/// `vp4d_world_builder_desc_init`, then set the map and the horizon.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_world_builder_desc {
    /// `sizeof(vp4d_world_builder_desc)`.
    pub struct_size: u32,
    /// Height-map cells along x, at least 1 (no default).
    pub map_nx: u32,
    /// Height-map cells along y, at least 1 (no default).
    pub map_ny: u32,
    /// Steps of the horizon, at least 1 (no default).
    pub steps: u32,
    /// `map_nx * map_ny` heights, x-major (`heights[i * map_ny + j]` is
    /// cell (x = i, y = j)), metres, copied during the call; NULL (default):
    /// a flat map, every height 0.
    pub heights: *const f64,
    /// Cell side, metres, > 0 (default 1).
    pub cell_size: f64,
    /// x of the corner of cell (0, 0), metres (default 0).
    pub origin_x: f64,
    /// y of the corner of cell (0, 0), metres (default 0).
    pub origin_y: f64,
    /// Step duration, seconds, > 0 (default 1).
    pub step_seconds: f64,
}

// SAFETY: #[repr(C)], the first field is `struct_size: u32` (asserted
// below), and the fields are integers, floats and nullable pointers; the
// same holds for the three impls after this one.
unsafe impl StructSize for vp4d_world_info {
    const NAME: &'static str = "vp4d_world_info";
}
// SAFETY: as above.
unsafe impl StructSize for vp4d_actor_desc {
    const NAME: &'static str = "vp4d_actor_desc";
}
// SAFETY: as above.
unsafe impl StructSize for vp4d_drone_desc {
    const NAME: &'static str = "vp4d_drone_desc";
    const FIRST_SIZE: usize = VP4D_DRONE_DESC_SIZE_V1 as usize;
}
// The first layout ends where the constant says.
const _: () = assert!(std::mem::offset_of!(vp4d_drone_desc, max_yaw_acceleration) == VP4D_DRONE_DESC_SIZE_V1 as usize);
// SAFETY: as above.
unsafe impl StructSize for vp4d_world_builder_desc {
    const NAME: &'static str = "vp4d_world_builder_desc";
}
// What the impls above rest on: `struct_size` is a u32 at offset 0.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_world_info, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_actor_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_drone_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_world_builder_desc, struct_size) == 0);
    let _: fn(&vp4d_world_info) -> u32 = |s| s.struct_size;
    let _: fn(&vp4d_actor_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_drone_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_world_builder_desc) -> u32 = |d| d.struct_size;
};

fn default_actor() -> vp4d_actor_desc {
    vp4d_actor_desc {
        struct_size: std::mem::size_of::<vp4d_actor_desc>() as u32,
        shape: VP4D_SHAPE_BOX,
        sides: 8,
        box_faces: VP4D_BOX_FACES_SIDES,
        length: 0.5,
        width: 0.6,
        radius: 0.35,
        height: 1.8,
        safety_radius: 0.0,
        poses: std::ptr::null(),
        steps: 0,
        name: std::ptr::null(),
    }
}

fn default_drone() -> vp4d_drone_desc {
    // A drone that a scene's camera node becomes: one set of defaults.
    let limits = crate::scenario::gltf::DEFAULT_LIMITS;
    vp4d_drone_desc {
        struct_size: std::mem::size_of::<vp4d_drone_desc>() as u32,
        reserved: 0,
        start: vp4d_pose::default(),
        camera: vp4d_camera::default(),
        tilt: 0.0,
        max_speed: limits.max_speed,
        max_yaw_rate: limits.max_yaw_rate,
        max_acceleration: limits.max_acceleration,
        safety_radius: crate::scenario::gltf::DEFAULT_DRONE_SAFETY_RADIUS,
        max_yaw_acceleration: limits.max_yaw_acceleration,
    }
}

fn default_builder() -> vp4d_world_builder_desc {
    vp4d_world_builder_desc {
        struct_size: std::mem::size_of::<vp4d_world_builder_desc>() as u32,
        map_nx: 0,
        map_ny: 0,
        steps: 0,
        heights: std::ptr::null(),
        cell_size: 1.0,
        origin_x: 0.0,
        origin_y: 0.0,
        step_seconds: 1.0,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: a 0.5 x 0.6 x 1.8 m box with one face per side, no safety
/// radius, no poses, no name (the cylinder fields: 8 sides of radius
/// 0.35 m). Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_actor_desc_init(desc: *mut vp4d_actor_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_actor_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_actor()) }
    })
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: at the origin, no camera (set one), tilt 0, 2 m/s, 0.8 rad/s,
/// 3 m/s^2, safety radius 0.5 m (the glTF importer's defaults). Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_drone_desc_init(desc: *mut vp4d_drone_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_drone_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_drone()) }
    })
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: no map size and no horizon (set them), a flat map of 1 m
/// cells from the origin, steps of 1 s. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_desc_init(desc: *mut vp4d_world_builder_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_world_builder_desc
        // of its struct_size bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_builder()) }
    })
}

/// The world behind a handle argument named `world`.
///
/// # Safety
///
/// `w` is NULL or a live world handle (header rule "handle").
pub(crate) unsafe fn world_ref<'a>(w: *const vp4d_world) -> Result<&'a World, Failure> {
    // SAFETY: a non-NULL `w` is a live handle from vp4d_world_load/_build,
    // never written after it was made (this function's contract).
    unsafe { ref_arg(w, "world") }.map(|w| &w.scenario.world)
}

/// Loads a scenario file (native YAML/JSON/TOML or GreedyPerspectives,
/// detected) into `*out`.
///
/// `path` is a NUL-terminated UTF-8 path, read during the call only. On
/// success `*out` owns a new world: free it with `vp4d_world_free`. On
/// failure `*out` is untouched. Thread-safe: any thread may load worlds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_load(path: *const c_char, out: *mut *mut vp4d_world) -> vp4d_status {
    guard(|| {
        // SAFETY: `path` is NULL or a NUL-terminated string the host does not
        // change during the call (header rule "string").
        let path = unsafe { utf8_path_arg(path, "path") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `path` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let s = Scenario::load(path)?;
        new_handle(out, vp4d_world { scenario: s });
        Ok(())
    })
}

/// Loads a scenario from `len` bytes of UTF-8 text in `format`
/// (`VP4D_FORMAT_*`); `text` need not be NUL-terminated, is read during the
/// call only and must not be NULL (even when `len` is 0). Relative file
/// references (height maps) resolve against the current directory.
/// Ownership and threads as `vp4d_world_load`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_load_from_memory(
    text: *const c_char,
    len: usize,
    format: u32,
    out: *mut *mut vp4d_world,
) -> vp4d_status {
    guard(|| {
        not_null(text, "text")?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `text` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let format = match format {
            VP4D_FORMAT_YAML => Format::Yaml,
            VP4D_FORMAT_JSON => Format::Json,
            VP4D_FORMAT_TOML => Format::Toml,
            other => return Err(invalid(format!("format = {other}: expected VP4D_FORMAT_YAML, _JSON or _TOML"))),
        };
        // SAFETY: `text` points to `len` readable bytes the host does not
        // change during the call (header rule "in"); c_char and u8 have the
        // same layout.
        let bytes = unsafe { slice_arg(text.cast::<u8>(), len, "text") }?;
        let text =
            std::str::from_utf8(bytes).map_err(|e| Failure(VP4D_STATUS_PARSE, format!("text is not UTF-8: {e}")))?;
        let s = Scenario::from_text(text, format, Path::new("."))?;
        new_handle(out, vp4d_world { scenario: s });
        Ok(())
    })
}

/// The path argument `name` as UTF-8 text.
///
/// # Safety
///
/// `p` is NULL or a NUL-terminated string the host does not change during
/// the call (header rule "string").
unsafe fn utf8_path_arg<'a>(p: *const c_char, name: &str) -> Result<&'a Path, Failure> {
    // SAFETY: this function's contract is cstr_arg's.
    let c = unsafe { cstr_arg(p, name) }?;
    c.to_str().map(Path::new).map_err(|_| invalid(format!("{name} is not UTF-8")))
}

/// `*count` = the start configurations in a GreedyPerspectives
/// `starts.csv` (`starts_csv`, a NUL-terminated UTF-8 path read during the
/// call only: rows `x,y,z,theta`, a header optional, one row per drone,
/// configuration after configuration) for `world`'s drones. IO or PARSE for
/// an unreadable or malformed file, INVALID_ARGUMENT for rows that are not
/// a whole number of configurations, each naming the file. Thread-safe on a
/// shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_start_configurations(
    world: *const vp4d_world,
    starts_csv: *const c_char,
    count: *mut u32,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { ref_arg(world, "world") }?;
        // SAFETY: `starts_csv` is NULL or a NUL-terminated string (header rule "string").
        let path = unsafe { utf8_path_arg(starts_csv, "starts_csv") }?;
        // SAFETY: `count` is NULL or writable for a uint32_t (header rule "out").
        let count = unsafe { out_arg(count, "count") }?;
        let sets = crate::scenario::gp::start_configurations(path, w.scenario.world.drones().len())?;
        let n = u32::try_from(sets.len())
            .map_err(|_| invalid(format!("starts_csv: {} configurations: more than a uint32_t counts", sets.len())))?;
        count.write(n);
        Ok(())
    })
}

/// A new world, `world` with its drones starting at configuration `k` (from
/// 0) of the GreedyPerspectives `starts_csv` (as for
/// `vp4d_world_start_configurations`), into `*out` (free it with
/// `vp4d_world_free`; `*out` is untouched on failure). The copy plans as
/// the scenario file would with those starts (`vp4d reproduce table-3.2`'s
/// runs); `world` is unchanged. OUT_OF_RANGE for a `k` the file does not
/// have; INVALID_ARGUMENT for a start the world cannot take (off the map,
/// in an obstacle), naming the set, the drone and the CSV row. Thread-safe
/// on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_with_starts(
    world: *const vp4d_world,
    starts_csv: *const c_char,
    k: u32,
    out: *mut *mut vp4d_world,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { ref_arg(world, "world") }?;
        // SAFETY: `starts_csv` is NULL or a NUL-terminated string (header rule "string").
        let path = unsafe { utf8_path_arg(starts_csv, "starts_csv") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let drones = w.scenario.world.drones().len();
        let sets = crate::scenario::gp::start_configurations(path, drones)?;
        if k as usize >= sets.len() {
            return Err(out_of_range(format!(
                "k = {k}: {} has {} start configurations of {drones} drones",
                path.display(),
                sets.len()
            )));
        }
        let s = w.scenario.with_start_configuration(&sets, k as usize, path)?;
        new_handle(out, vp4d_world { scenario: s });
        Ok(())
    })
}

/// Frees a world. NULL is a no-op. No other call may use the world during
/// or after this call (engines and plans made from it stay valid: they
/// hold what they need).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_free(world: *mut vp4d_world) {
    // SAFETY: `world` is NULL or a handle from vp4d_world_load/_build that
    // the host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(world) }
}

/// Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
/// rest is written on success) with the world's counts. Thread-safe on a
/// shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_get_info(world: *const vp4d_world, info: *mut vp4d_world_info) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        let value = vp4d_world_info {
            struct_size: std::mem::size_of::<vp4d_world_info>() as u32,
            actors: w.actors().len() as u32,
            faces: w.face_count() as u32,
            drones: w.drones().len() as u32,
            steps: w.time().horizon as u32,
            map_nx: w.map().nx() as u32,
            map_ny: w.map().ny() as u32,
            set_triangles: w.set().triangle_count() as u32,
            cell_size: w.map().cell_size(),
            step_seconds: w.time().step,
        };
        // SAFETY: `info` is NULL or a caller-owned vp4d_world_info of at
        // least its struct_size bytes, apart from the world (header rules
        // "out" and "struct_size").
        unsafe { write_out(info, "info", value) }
    })
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written on success) with drone `drone` of the world as
/// `vp4d_world_builder_add_drone` takes it: its start, its camera (image
/// size, focal length, principal point, and mount tilt, so that a host can
/// match its own camera's field of view and gimbal), its limits and its
/// safety radius. OUT_OF_RANGE for a drone the
/// world lacks. Thread-safe on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_get_drone(
    world: *const vp4d_world,
    drone: u32,
    desc: *mut vp4d_drone_desc,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        let d = w
            .drones()
            .get(drone as usize)
            .ok_or_else(|| out_of_range(format!("drone = {drone}: the world has {} drones", w.drones().len())))?;
        let c = &d.camera;
        let value = vp4d_drone_desc {
            struct_size: std::mem::size_of::<vp4d_drone_desc>() as u32,
            reserved: 0,
            start: d.start.into(),
            camera: vp4d_camera {
                width: c.width,
                height: c.height,
                focal_px: c.focal_px,
                cx: c.principal_point.x,
                cy: c.principal_point.y,
            },
            tilt: c.tilt,
            max_speed: d.limits.max_speed,
            max_yaw_rate: d.limits.max_yaw_rate,
            max_acceleration: d.limits.max_acceleration,
            safety_radius: d.safety_radius,
            max_yaw_acceleration: d.limits.max_yaw_acceleration,
        };
        // SAFETY: `desc` is NULL or a caller-owned vp4d_drone_desc of at
        // least its struct_size bytes, apart from the world (header rules
        // "out" and "struct_size").
        unsafe { write_out(desc, "desc", value) }
    })
}

/// Starts a world from `*desc` (see `vp4d_world_builder_desc`; read during
/// the call only, the heights copied). On success `*out` owns the builder:
/// finish it with `vp4d_world_builder_build` and free it with
/// `vp4d_world_builder_free`. Thread-safe; the new builder then needs
/// exclusive access (one call at a time, from any thread).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_new(
    desc: *const vp4d_world_builder_desc,
    out: *mut *mut vp4d_world_builder,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a vp4d_world_builder_desc of its
        // struct_size bytes, unchanged during the call (header rules "in"
        // and "struct_size").
        let d = unsafe { read_desc(desc, "desc", default_builder()) }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `desc` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let (nx, ny) = (d.map_nx as usize, d.map_ny as usize);
        for (name, v) in [("desc.map_nx", d.map_nx), ("desc.map_ny", d.map_ny), ("desc.steps", d.steps)] {
            if v == 0 {
                return Err(invalid(format!("{name} = 0: must be at least 1 (it has no default)")));
            }
        }
        let n = nx.checked_mul(ny).ok_or_else(|| invalid(format!("map_nx * map_ny overflows ({nx} x {ny})")))?;
        if n > 1 << 28 {
            return Err(invalid(format!("desc.map_nx * desc.map_ny = {n}: too many cells (at most 2^28)")));
        }
        // The copy of the heights is the builder's.
        crate::budget::check_one(
            "the world builder",
            "desc.map_nx * desc.map_ny",
            n,
            "for the heights",
            n as f64 * 8.0,
        )?;
        let h = if d.heights.is_null() {
            vec![0.0; n]
        } else {
            // SAFETY: `heights` points to map_nx * map_ny = n doubles the host
            // does not change during the call (header rule "in").
            unsafe { slice_arg(d.heights, n, "desc.heights") }?.to_vec()
        };
        let map = HeightMap::new(nx, ny, d.cell_size, DVec2::new(d.origin_x, d.origin_y), h)
            .map_err(|e| e.at("height_map"))?;
        let time = TimeGrid { horizon: d.steps as usize, step: d.step_seconds };
        let b = World::builder(map, time).name("built");
        new_handle(out, vp4d_world_builder { inner: Some(b), meshes: 0, set_triangles: 0 });
        Ok(())
    })
}

/// The unbuilt builder behind a handle argument named `builder`.
///
/// # Safety
///
/// `b` is NULL or a live builder handle no other call uses meanwhile
/// (header rule "handle").
unsafe fn builder_mut<'a>(b: *mut vp4d_world_builder) -> Result<&'a mut WorldBuilder, Failure> {
    // SAFETY: a non-NULL `b` is a live handle from vp4d_world_builder_new
    // to which this call has exclusive access (this function's contract).
    let b = unsafe { mut_arg(b, "builder") }?;
    b.inner.as_mut().ok_or_else(|| invalid("builder was already built".into()))
}

/// Adds a box or cylinder actor (`desc`, see `vp4d_actor_desc`, with its
/// poses). Values are checked when the world is built. `desc`, its poses
/// and its name are copied, read during the call only. The builder needs
/// exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_actor(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_actor_desc,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let b = unsafe { builder_mut(builder) }?;
        // SAFETY: `desc` is NULL or a vp4d_actor_desc of its struct_size
        // bytes, unchanged during the call (header rules "in" and
        // "struct_size").
        let d = unsafe { read_desc(desc, "desc", default_actor()) }?;
        // SAFETY: `poses` is NULL or points to `steps` poses the host does
        // not change during the call (header rule "in").
        let poses = unsafe { slice_arg(d.poses, d.steps, "desc.poses") }?;
        let shape = match d.shape {
            VP4D_SHAPE_BOX => ActorShape::Box {
                length: d.length,
                width: d.width,
                height: d.height,
                faces: match d.box_faces {
                    VP4D_BOX_FACES_SIDES => BoxFaces::Sides,
                    VP4D_BOX_FACES_TRIANGLES => BoxFaces::Triangles,
                    other => {
                        return Err(invalid(format!(
                            "desc.box_faces = {other}: expected VP4D_BOX_FACES_SIDES or VP4D_BOX_FACES_TRIANGLES"
                        )));
                    }
                },
            },
            VP4D_SHAPE_CYLINDER => ActorShape::Cylinder { sides: d.sides, radius: d.radius, height: d.height },
            other => {
                return Err(invalid(format!("desc.shape = {other}: expected VP4D_SHAPE_BOX or VP4D_SHAPE_CYLINDER")));
            }
        };
        // SAFETY: `name` is NULL or a NUL-terminated string the host does
        // not change during the call (header rule "string").
        let name = unsafe { opt_name(d.name, "desc.name") }?;
        let spec = ActorSpec {
            name,
            shape,
            trajectory: poses.iter().map(|p| Pose2::new(p.x, p.y, p.yaw)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: d.safety_radius,
            placements: None,
        };
        b.add_actor(spec);
        Ok(())
    })
}

/// An optional display name: `None` for NULL.
///
/// # Safety
///
/// `p` is NULL or a NUL-terminated string nothing writes during the call
/// (header rule "string").
unsafe fn opt_name(p: *const c_char, arg: &str) -> Result<Option<String>, Failure> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: a non-NULL `p` is a NUL-terminated string (this function's contract).
    let c = unsafe { cstr_arg(p, arg) }?;
    Ok(Some(c.to_str().map_err(|_| invalid(format!("{arg} is not UTF-8")))?.to_string()))
}

/// Adds a drone. Values are checked when the world is built. `desc` is
/// copied, read during the call only. The builder needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_drone(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_drone_desc,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let b = unsafe { builder_mut(builder) }?;
        // SAFETY: `desc` is NULL or a vp4d_drone_desc of its struct_size
        // bytes, unchanged during the call (header rules "in" and
        // "struct_size").
        let d = unsafe { read_desc(desc, "desc", default_drone()) }?;
        let c = d.camera;
        let mut camera = Camera::new(c.focal_px, c.width, c.height, d.tilt);
        if let Some(p) = c.principal_point() {
            camera.principal_point = p;
        }
        let drone = Drone {
            name: String::new(),
            start: DronePose::new(d.start.x, d.start.y, d.start.z, d.start.yaw),
            camera,
            limits: MotionLimits::new(d.max_speed, d.max_yaw_rate)
                .with_acceleration(d.max_acceleration)
                .with_yaw_acceleration(d.max_yaw_acceleration),
            safety_radius: d.safety_radius,
        };
        b.add_drone(drone);
        Ok(())
    })
}

/// A mesh actor for `vp4d_world_builder_add_mesh_actor`; fill with
/// `vp4d_mesh_actor_desc_init`, then set the geometry and the poses. Every
/// array is read during the call only (the builder copies it).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct vp4d_mesh_actor_desc {
    /// `sizeof(vp4d_mesh_actor_desc)`.
    pub struct_size: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// `3 * vertex_count` doubles: x, y, z of each vertex in the actor's
    /// local frame (metres; x forward, y left, z up, base on z = 0 at the
    /// pose's point).
    pub vertices: *const f64,
    /// Number of vertices.
    pub vertex_count: usize,
    /// `3 * triangle_count` vertex indices; triangles wind counter-clockwise
    /// seen from outside.
    pub indices: *const u32,
    /// Number of triangles, 1 to `VP4D_MAX_MESH_ACTOR_TRIANGLES`.
    pub triangle_count: usize,
    /// NULL: every triangle is its own coverage face. Else `triangle_count`
    /// face ids, one per triangle: the triangles with id f make face f, so
    /// the ids must be 0 .. F-1 with every one used (face f's triangles in
    /// index order).
    pub face_ids: *const u32,
    /// `steps` ground poses (x, y, yaw): the mesh turned by yaw about z,
    /// its base on the ground. NULL when `placements` is given.
    pub poses: *const vp4d_pose2,
    /// `7 * steps` doubles: a full rigid placement of the local frame per
    /// step, x, y, z (translation, metres), qx, qy, qz, qw (a unit
    /// quaternion, scalar last as in glTF; normalised when its norm is
    /// within 1e-3 of 1). Planning uses each placement's ground pose (its
    /// origin's x, y and the heading of its local +x). NULL when `poses`
    /// is given.
    pub placements: *const f64,
    /// Number of steps of `poses` or `placements`: the world's horizon.
    pub steps: usize,
    /// Radius drones keep clear of, metres.
    pub safety_radius: f64,
    /// NUL-terminated UTF-8 display name; NULL: `actor<index>`.
    pub name: *const c_char,
    /// NULL: a rigid mesh (`vertices`). Else a mesh the host deformed (a
    /// skinned or morphing character): `3 * vertex_count * steps` doubles,
    /// the `vertex_count` vertices of step 0 in the local frame (placed by
    /// that step's pose or placement), then step 1's, and so on; `vertices`
    /// must then be NULL. The same triangles and faces at every step; each
    /// step's face areas are its own. Since 0.5.0.
    pub frames: *const f64,
    /// NULL, or `face_count` NUL-terminated UTF-8 names, one per face in
    /// face id order (a character's body parts); needs `face_ids`, or one
    /// name per triangle without them. Only with `frames`. Since 0.5.0.
    pub face_names: *const *const c_char,
    /// Number of `face_names`.
    pub face_count: usize,
}

/// `struct_size` of a `vp4d_mesh_actor_desc` from a header before 0.5.0
/// (without `frames`, `face_names` and `face_count`).
pub const VP4D_MESH_ACTOR_DESC_SIZE_V1: u32 = 88;

// SAFETY: #[repr(C)], its first field is `struct_size: u32` (asserted
// below), and its fields are integers, floats and nullable pointers.
unsafe impl StructSize for vp4d_mesh_actor_desc {
    const NAME: &'static str = "vp4d_mesh_actor_desc";
    const FIRST_SIZE: usize = VP4D_MESH_ACTOR_DESC_SIZE_V1 as usize;
}
const _: () = assert!(std::mem::offset_of!(vp4d_mesh_actor_desc, struct_size) == 0);
// The first layout ends where the constant says.
const _: () = assert!(std::mem::offset_of!(vp4d_mesh_actor_desc, frames) == VP4D_MESH_ACTOR_DESC_SIZE_V1 as usize);

/// Most vertices of one mesh passed in.
const MAX_VERTICES: usize = 3 * MAX_SET_TRIANGLES;

/// The vertices `(p, 3 * count)` and triangles `(q, 3 * triangles)` of a
/// mesh, checked (counts first, so that a huge claim is refused before
/// anything is read or allocated; then finite vertices and indices in
/// range), named as the C caller wrote them (`vertices[7]`, `indices[4]`).
///
/// # Safety
///
/// `p` and `q` are NULL or point to `3 * count` doubles and `3 * triangles`
/// indices that nothing writes during the call (header rule "in").
unsafe fn mesh_arrays(
    (p, count, vname): (*const f64, usize, &str),
    (q, triangles, iname): (*const u32, usize, &str),
    max_triangles: usize,
) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), Failure> {
    let tname = iname.replace("indices", "triangle_count");
    let cname = vname.replace("vertices", "vertex_count");
    if triangles == 0 {
        return Err(invalid(format!("{tname} = 0: a mesh needs at least one triangle")));
    }
    if triangles > max_triangles {
        return Err(invalid(format!("{tname} = {triangles}: at most {max_triangles} are accepted")));
    }
    // Unused vertices are harmless (a shared vertex buffer), but not
    // without bound: no mesh needs more than three per accepted triangle.
    if count == 0 || count > MAX_VERTICES {
        return Err(invalid(format!("{cname} = {count}: expected 1 to {MAX_VERTICES} vertices")));
    }
    // SAFETY: `p` is NULL or points to 3 * count doubles the host does not
    // change during the call (this function's contract); 3 * count cannot
    // overflow (count <= 3 * 2^24).
    let v = unsafe { slice_arg(p, 3 * count, vname) }?;
    // SAFETY: as above for `q` and its 3 * triangles indices.
    let ix = unsafe { slice_arg(q, 3 * triangles, iname) }?;
    const AXES: [&str; 3] = ["x", "y", "z"];
    if let Some(k) = v.iter().position(|c| !c.is_finite()) {
        return Err(invalid(format!("{vname}[{k}] = {}: must be finite (vertex {}, {})", v[k], k / 3, AXES[k % 3])));
    }
    if let Some(k) = ix.iter().position(|&i| i as usize >= count) {
        return Err(invalid(format!(
            "{iname}[{k}] = {}: vertex index out of range ({cname} = {count}; triangle {})",
            ix[k],
            k / 3
        )));
    }
    let vertices = v.chunks_exact(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect();
    let tris = ix.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok((vertices, tris))
}

/// Adds a static triangle mesh of the set (an occluder for coverage and an
/// obstacle for planning, beside the height map): `vertex_count` vertices
/// at `vertices` (x, y, z each, world frame, metres, z up) and
/// `triangle_count` triangles at `indices` (three vertex indices each;
/// two-sided, so winding does not matter). `name` is a NUL-terminated
/// UTF-8 display name, or NULL for `mesh<k>`. Checked here: counts (at
/// least one triangle, at most `VP4D_MAX_SET_TRIANGLES` over all the
/// builder's meshes, refused before the arrays are read), finite vertices,
/// indices in range; the message names the array element and its value,
/// and the builder is unchanged on failure. The arrays are copied and read
/// during the call only. The builder needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_mesh(
    builder: *mut vp4d_world_builder,
    name: *const c_char,
    vertices: *const f64,
    vertex_count: usize,
    indices: *const u32,
    triangle_count: usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let handle = unsafe { mut_arg(builder, "builder") }?;
        if handle.inner.is_none() {
            return Err(invalid("builder was already built".into()));
        }
        // SAFETY: `name` is NULL or a NUL-terminated string the host does
        // not change during the call (header rule "string").
        let name = unsafe { opt_name(name, "name") }?.unwrap_or_else(|| format!("mesh{}", handle.meshes));
        let room = MAX_SET_TRIANGLES - handle.set_triangles;
        if triangle_count > room {
            return Err(invalid(format!(
                "triangle_count = {triangle_count}: the builder holds {} set triangles, and at most \
                 {MAX_SET_TRIANGLES} are accepted over all meshes",
                handle.set_triangles
            )));
        }
        // SAFETY: `vertices` and `indices` are NULL or point to
        // 3 * vertex_count doubles and 3 * triangle_count indices the host
        // does not change during the call (header rule "in").
        let (v, t) =
            unsafe { mesh_arrays((vertices, vertex_count, "vertices"), (indices, triangle_count, "indices"), room) }?;
        let b = handle.inner.as_mut().expect("checked above");
        b.add_mesh(SetMesh::new(name, v, t));
        handle.meshes += 1;
        handle.set_triangles += triangle_count;
        Ok(())
    })
}

fn default_mesh_actor() -> vp4d_mesh_actor_desc {
    vp4d_mesh_actor_desc {
        struct_size: std::mem::size_of::<vp4d_mesh_actor_desc>() as u32,
        reserved: 0,
        vertices: std::ptr::null(),
        vertex_count: 0,
        indices: std::ptr::null(),
        triangle_count: 0,
        face_ids: std::ptr::null(),
        poses: std::ptr::null(),
        placements: std::ptr::null(),
        steps: 0,
        safety_radius: 0.0,
        name: std::ptr::null(),
        frames: std::ptr::null(),
        face_names: std::ptr::null(),
        face_count: 0,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: no geometry, no poses, safety radius 0, no name. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_mesh_actor_desc_init(desc: *mut vp4d_mesh_actor_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_mesh_actor_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_mesh_actor()) }
    })
}

/// The coverage faces of `face_ids` (one id per triangle, 0 .. F-1 each used).
fn faces_of(ids: &[u32]) -> Result<Vec<Vec<u32>>, Failure> {
    let n = ids.len();
    if let Some(k) = ids.iter().position(|&f| f as usize >= n) {
        return Err(invalid(format!(
            "desc.face_ids[{k}] = {}: face ids run from 0 to triangle_count - 1 = {}",
            ids[k],
            n - 1
        )));
    }
    let faces = ids.iter().map(|&f| f as usize + 1).max().unwrap_or(0);
    let mut out = vec![Vec::new(); faces];
    for (t, &f) in ids.iter().enumerate() {
        out[f as usize].push(t as u32);
    }
    if let Some(f) = out.iter().position(Vec::is_empty) {
        return Err(invalid(format!(
            "desc.face_ids: face {f} has no triangle (the ids must be 0 .. F-1 with every one used; the largest is {})",
            faces - 1
        )));
    }
    Ok(out)
}

/// The rigid placement of one `(x, y, z, qx, qy, qz, qw)` record, number `k`.
fn placement(k: usize, r: &[f64]) -> Result<DAffine3, Failure> {
    const NAMES: [&str; 7] = ["x", "y", "z", "qx", "qy", "qz", "qw"];
    if let Some(c) = r.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!(
            "desc.placements[{}] = {}: must be finite (step {k}, {})",
            7 * k + c,
            r[c],
            NAMES[c]
        )));
    }
    let q = match check::unit_quaternion(DQuat::from_xyzw(r[3], r[4], r[5], r[6])) {
        Ok(q) => q,
        Err(norm) => {
            return Err(invalid(format!(
                "desc.placements[{}..{}] = ({}, {}, {}, {}): the rotation of step {k} must be a unit quaternion (norm {norm})",
                7 * k + 3,
                7 * k + 7,
                r[3],
                r[4],
                r[5],
                r[6]
            )));
        }
    };
    Ok(DAffine3::from_rotation_translation(q, DVec3::new(r[0], r[1], r[2])))
}

/// Adds a mesh actor (`desc`, see `vp4d_mesh_actor_desc`): its triangles
/// in its local frame, optional face groups, and per step either a ground
/// pose or a full rigid placement (exactly one of `poses`, `placements`).
/// Checked here: counts (refused before the arrays are read), finite
/// vertices, indices in range, face ids, finite placements with unit
/// quaternions; the rest (degenerate triangles, the trajectory against the
/// map and the horizon) when the world is built. The message names the
/// field and the value, and the builder is unchanged on failure.
/// Everything is copied and read during the call only. The builder needs
/// exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_mesh_actor(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_mesh_actor_desc,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let b = unsafe { builder_mut(builder) }?;
        // SAFETY: `desc` is NULL or a vp4d_mesh_actor_desc of its
        // struct_size bytes, unchanged during the call (header rules "in"
        // and "struct_size").
        let d = unsafe { read_desc(desc, "desc", default_mesh_actor()) }?;
        // SAFETY: the desc's arrays are NULL or hold the lengths it states,
        // unchanged during the call (header rule "in").
        if !d.frames.is_null() && !d.vertices.is_null() {
            return Err(invalid(
                "desc.vertices and desc.frames are both set: a deforming mesh gives frames only".into(),
            ));
        }
        let deforming = !d.frames.is_null();
        // A deforming mesh's triangles are checked against its first frame
        // here, its other frames below.
        // SAFETY: the arrays are NULL or hold the lengths the desc states
        // (header rule "in"); `frames` starts with step 0's 3 * vertex_count
        // doubles.
        let (vertices, triangles) = unsafe {
            mesh_arrays(
                if deforming {
                    (d.frames, d.vertex_count, "desc.frames")
                } else {
                    (d.vertices, d.vertex_count, "desc.vertices")
                },
                (d.indices, d.triangle_count, "desc.indices"),
                MAX_MESH_TRIANGLES,
            )
        }?;
        let faces = if d.face_ids.is_null() {
            None
        } else {
            // SAFETY: a non-NULL `face_ids` points to triangle_count ids the
            // host does not change during the call (header rule "in").
            Some(faces_of(unsafe { slice_arg(d.face_ids, d.triangle_count, "desc.face_ids") }?)?)
        };
        if d.steps == 0 {
            return Err(invalid("desc.steps = 0: an actor needs one pose per step".into()));
        }
        let (trajectory, placements) = match (d.poses.is_null(), d.placements.is_null()) {
            (false, true) => {
                // SAFETY: `poses` points to `steps` poses the host does not
                // change during the call (header rule "in").
                let p = unsafe { slice_arg(d.poses, d.steps, "desc.poses") }?;
                (p.iter().map(|p| Pose2::new(p.x, p.y, p.yaw)).collect(), None)
            }
            (true, false) => {
                let n = d.steps.checked_mul(7).ok_or_else(|| invalid(format!("desc.steps = {}: too many", d.steps)))?;
                // SAFETY: `placements` points to 7 * steps doubles the host
                // does not change during the call (header rule "in").
                let raw = unsafe { slice_arg(d.placements, n, "desc.placements") }?;
                let m: Vec<DAffine3> =
                    raw.chunks_exact(7).enumerate().map(|(k, r)| placement(k, r)).collect::<Result<_, _>>()?;
                (m.iter().map(placement_pose).collect(), Some(m))
            }
            (true, true) => {
                return Err(Failure(
                    VP4D_STATUS_NULL_ARGUMENT,
                    "desc.poses and desc.placements are both NULL: set one of them".into(),
                ));
            }
            (false, false) => {
                return Err(invalid("desc.poses and desc.placements are both set: give one of them".into()));
            }
        };
        // SAFETY: `name` is NULL or a NUL-terminated string the host does
        // not change during the call (header rule "string").
        let name = unsafe { opt_name(d.name, "desc.name") }?;
        let shape = if deforming {
            // SAFETY: `frames` points to 3 * vertex_count * steps doubles and
            // `face_names` is NULL or points to face_count strings, unchanged
            // during the call (header rules "in" and "string").
            unsafe { deforming_shape(&d, triangles, faces) }?
        } else {
            if !d.face_names.is_null() {
                return Err(invalid(
                    "desc.face_names is set without desc.frames: only deforming meshes name faces".into(),
                ));
            }
            ActorShape::Mesh { vertices, triangles, faces }
        };
        b.add_actor(ActorSpec {
            name,
            shape,
            trajectory,
            extend: TrajectoryExtend::Exact,
            safety_radius: d.safety_radius,
            placements,
        });
        Ok(())
    })
}

/// The deforming mesh of a `vp4d_mesh_actor_desc` with `frames`: every
/// step's vertices (refused by their count against the memory budget before
/// they are copied; finite), the faces and their names.
///
/// # Safety
///
/// `d.frames` points to `3 * d.vertex_count * d.steps` doubles and
/// `d.face_names` is NULL or points to `d.face_count` NUL-terminated
/// strings, none of which the host changes during the call.
unsafe fn deforming_shape(
    d: &vp4d_mesh_actor_desc,
    triangles: Vec<[u32; 3]>,
    faces: Option<Vec<Vec<u32>>>,
) -> Result<ActorShape, Failure> {
    let n =
        d.vertex_count.checked_mul(3).and_then(|v| v.checked_mul(d.steps)).ok_or_else(|| {
            invalid(format!("desc.steps = {}: too many frames of {} vertices", d.steps, d.vertex_count))
        })?;
    crate::budget::check_one(
        "copying the deformed frames",
        "desc.frames",
        format!("{} steps x {} vertices", d.steps, d.vertex_count),
        "of deformed vertices",
        n as f64 * 8.0,
    )?;
    // SAFETY: `frames` holds n doubles (this function's contract).
    let raw = unsafe { slice_arg(d.frames, n, "desc.frames") }?;
    if let Some(k) = raw.iter().position(|c| !c.is_finite()) {
        let per = 3 * d.vertex_count;
        return Err(invalid(format!(
            "desc.frames[{k}] = {}: must be finite (step {}, vertex {})",
            raw[k],
            k / per,
            (k % per) / 3
        )));
    }
    let frames: Vec<Vec<DVec3>> = raw
        .chunks_exact(3 * d.vertex_count)
        .map(|f| f.chunks_exact(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect())
        .collect();
    let faces = faces.unwrap_or_else(|| (0..triangles.len() as u32).map(|t| vec![t]).collect());
    let face_names = if d.face_names.is_null() {
        Vec::new()
    } else {
        if d.face_count != faces.len() {
            return Err(invalid(format!(
                "desc.face_count = {}: expected one name per face ({})",
                d.face_count,
                faces.len()
            )));
        }
        // SAFETY: `face_names` points to face_count pointers (this function's contract).
        let names = unsafe { slice_arg(d.face_names, d.face_count, "desc.face_names") }?;
        names
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                // SAFETY: each is a NUL-terminated string (this function's contract).
                let name = unsafe { opt_name(p, &format!("desc.face_names[{k}]")) }?;
                name.ok_or_else(|| Failure(VP4D_STATUS_NULL_ARGUMENT, format!("desc.face_names[{k}] is NULL")))
            })
            .collect::<Result<Vec<_>, _>>()?
    };
    Ok(ActorShape::Deforming(std::sync::Arc::new(DeformingMesh { frames, triangles, faces, face_names })))
}

/// Validates everything and builds the world into `*out` (owned by the
/// caller, free with `vp4d_world_free`). The builder is used up either way
/// (free it afterwards); the message names the bad field on failure. The
/// builder needs exclusive access; the world is then shareable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_build(
    builder: *mut vp4d_world_builder,
    out: *mut *mut vp4d_world,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // the builder (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let b = unsafe { mut_arg(builder, "builder") }?;
        let inner = b.inner.take().ok_or_else(|| invalid("builder was already built".into()))?;
        let world = inner.build()?;
        new_handle(
            out,
            vp4d_world { scenario: Scenario { world, planner: None, source: None, geo: None, warnings: Vec::new() } },
        );
        Ok(())
    })
}

/// Frees a builder (built or not). NULL is a no-op. No other call may use
/// the builder during or after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_free(builder: *mut vp4d_world_builder) {
    // SAFETY: `builder` is NULL or a handle from vp4d_world_builder_new that
    // the host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(builder) }
}
