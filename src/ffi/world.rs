//! Worlds: loading from files or memory, a builder for hosts that hold
//! their scene in memory, and counts.

use std::ffi::c_char;
use std::path::Path;

use glam::DVec2;

use super::status::*;
use crate::scenario::{Format, Scenario};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, TimeGrid,
    TrajectoryExtend, World, WorldBuilder,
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
}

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

/// Counts and sizes of a world.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_world_info_t {
    /// Set to `sizeof(vp4d_world_info_t)` by the caller.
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
    /// Reserved, 0.
    pub reserved: u32,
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

/// An actor for `vp4d_world_builder_add_actor`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_actor_desc {
    /// `sizeof(vp4d_actor_desc)`.
    pub struct_size: u32,
    /// `VP4D_SHAPE_BOX` or `VP4D_SHAPE_CYLINDER`.
    pub shape: u32,
    /// Box: 1 = one face per triangle (12), 0 = one per side (6). Cylinder: number of sides.
    pub faces_or_sides: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Box length along the actor's heading, metres (box only).
    pub length: f64,
    /// Box width, metres (box only).
    pub width: f64,
    /// Cylinder circumradius, metres (cylinder only).
    pub radius: f64,
    /// Height, metres.
    pub height: f64,
    /// Radius drones keep clear of, metres.
    pub safety_radius: f64,
}

/// A drone for `vp4d_world_builder_add_drone`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_drone_desc {
    /// `sizeof(vp4d_drone_desc)`.
    pub struct_size: u32,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// 1: use `cx, cy`; 0: the image centre.
    pub has_principal_point: u32,
    /// Pose at t = 0.
    pub start: vp4d_pose,
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Principal point, pixels (see `has_principal_point`).
    pub cx: f64,
    /// Principal point, pixels.
    pub cy: f64,
    /// Mount tilt from straight down, radians.
    pub tilt: f64,
    /// m/s.
    pub max_speed: f64,
    /// rad/s.
    pub max_yaw_rate: f64,
    /// Metres.
    pub safety_radius: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_world_info_t {
    const NAME: &'static str = "vp4d_world_info_t";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_actor_desc {
    const NAME: &'static str = "vp4d_actor_desc";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_drone_desc {
    const NAME: &'static str = "vp4d_drone_desc";
}
// What the three impls above rest on: `struct_size` is a u32 at offset 0.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_world_info_t, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_actor_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_drone_desc, struct_size) == 0);
    let _: fn(&vp4d_world_info_t) -> u32 = |s| s.struct_size;
    let _: fn(&vp4d_actor_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_drone_desc) -> u32 = |d| d.struct_size;
};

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
        let path = unsafe { cstr_arg(path, "path") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `path` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let path = path.to_str().map_err(|_| invalid("path is not UTF-8".into()))?;
        let s = Scenario::load(Path::new(path))?;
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
pub unsafe extern "C" fn vp4d_world_info(world: *const vp4d_world, info: *mut vp4d_world_info_t) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_world_info_t of at
        // least its struct_size bytes, apart from the world (header rules
        // "out" and "struct_size").
        let out = unsafe { sized_out_arg(info, "info") }?;
        out.write(vp4d_world_info_t {
            struct_size: std::mem::size_of::<vp4d_world_info_t>() as u32,
            actors: w.actors().len() as u32,
            faces: w.face_count() as u32,
            drones: w.drones().len() as u32,
            steps: w.time().horizon as u32,
            map_nx: w.map().nx() as u32,
            map_ny: w.map().ny() as u32,
            reserved: 0,
            cell_size: w.map().cell_size(),
            step_seconds: w.time().step,
        });
        Ok(())
    })
}

/// Starts a world: a height map of `nx * ny` cells (x-major:
/// `heights[i * ny + j]` is cell (x = i, y = j), metres), `cell_size`
/// metres, corner of cell (0, 0) at (`origin_x`, `origin_y`); `horizon`
/// steps of `step` seconds. `heights` must not be NULL; the heights are
/// copied (the array may be freed once the call returns). On success `*out` owns the builder: finish it
/// with `vp4d_world_builder_build` and free it with
/// `vp4d_world_builder_free`. Thread-safe; the new builder then needs
/// exclusive access (one call at a time, from any thread).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_new(
    heights: *const f64,
    nx: usize,
    ny: usize,
    cell_size: f64,
    origin_x: f64,
    origin_y: f64,
    horizon: u32,
    step: f64,
    out: *mut *mut vp4d_world_builder,
) -> vp4d_status {
    guard(|| {
        not_null(heights, "heights")?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `heights` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let n = nx.checked_mul(ny).ok_or_else(|| invalid(format!("nx * ny overflows ({nx} x {ny})")))?;
        if n > 1 << 28 {
            return Err(invalid(format!("nx * ny = {n}: too many cells")));
        }
        // SAFETY: `heights` points to nx * ny = n doubles the host does not
        // change during the call (header rule "in"; the length is nx * ny).
        let h = unsafe { slice_arg(heights, n, "heights") }?.to_vec();
        let map =
            HeightMap::new(nx, ny, cell_size, DVec2::new(origin_x, origin_y), h).map_err(|e| e.at("height_map"))?;
        let b = World::builder(map, TimeGrid { horizon: horizon as usize, step }).name("built");
        new_handle(out, vp4d_world_builder { inner: Some(b) });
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

/// Adds an actor with `len` trajectory poses (one per step; `trajectory`
/// may be NULL when `len` is 0). Values are checked when the world is
/// built. `desc` and the poses are copied, read during the call only. The
/// builder needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_actor(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_actor_desc,
    trajectory: *const vp4d_pose2,
    len: usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `builder` is NULL or a live builder handle this call has to
        // itself (header rule "handle").
        let b = unsafe { builder_mut(builder) }?;
        // SAFETY: `desc` is NULL or a vp4d_actor_desc with struct_size set,
        // whole when that is sizeof(vp4d_actor_desc), unchanged during the
        // call (header rules "in" and "struct_size").
        let d = unsafe { sized_ref_arg(desc, "desc") }?;
        // SAFETY: `trajectory` is NULL or points to `len` poses the host does
        // not change during the call (header rule "in").
        let poses = unsafe { slice_arg(trajectory, len, "trajectory") }?;
        let shape = match d.shape {
            VP4D_SHAPE_BOX => ActorShape::Box {
                length: d.length,
                width: d.width,
                height: d.height,
                faces: if d.faces_or_sides == 1 { BoxFaces::Triangles } else { BoxFaces::Sides },
            },
            VP4D_SHAPE_CYLINDER => ActorShape::Cylinder { sides: d.faces_or_sides, radius: d.radius, height: d.height },
            other => {
                return Err(invalid(format!("desc.shape = {other}: expected VP4D_SHAPE_BOX or VP4D_SHAPE_CYLINDER")));
            }
        };
        let spec = ActorSpec {
            name: None,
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
        // SAFETY: `desc` is NULL or a vp4d_drone_desc with struct_size set,
        // whole when that is sizeof(vp4d_drone_desc), unchanged during the
        // call (header rules "in" and "struct_size").
        let d = unsafe { sized_ref_arg(desc, "desc") }?;
        let mut camera = Camera::new(d.focal_px, d.width, d.height, d.tilt);
        if d.has_principal_point != 0 {
            camera.principal_point = DVec2::new(d.cx, d.cy);
        }
        let drone = Drone {
            name: String::new(),
            start: DronePose::new(d.start.x, d.start.y, d.start.z, d.start.yaw),
            camera,
            limits: MotionLimits { max_speed: d.max_speed, max_yaw_rate: d.max_yaw_rate },
            safety_radius: d.safety_radius,
        };
        b.add_drone(drone);
        Ok(())
    })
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
        new_handle(out, vp4d_world { scenario: Scenario { world, planner: None, source: None } });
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
