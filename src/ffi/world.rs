//! Worlds: loading from files or memory, a builder for hosts that hold
//! their scene in memory, and counts.

use std::ffi::{CStr, c_char};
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

pub(crate) unsafe fn world_ref<'a>(w: *const vp4d_world) -> Result<&'a World, Failure> {
    // SAFETY: a non-null world comes from vp4d_world_load/_build (caller contract).
    unsafe { w.as_ref() }.map(|w| &w.scenario.world).ok_or_else(|| null("world"))
}

fn check_size(given: u32, expected: usize, name: &str) -> FfiResult {
    if (given as usize) < expected {
        return Err(invalid(format!("{name}.struct_size = {given}: expected {expected} (set it to sizeof({name}))")));
    }
    Ok(())
}

unsafe fn write_world(out: *mut *mut vp4d_world, scenario: Scenario) {
    // SAFETY: out was checked non-null by the caller of this helper.
    unsafe { *out = Box::into_raw(Box::new(vp4d_world { scenario })) };
}

/// Loads a scenario file (native YAML/JSON/TOML or GreedyPerspectives,
/// detected) into `*out`.
///
/// `path` is a NUL-terminated UTF-8 path. On success `*out` owns a new world:
/// free it with `vp4d_world_free`. On failure `*out` is untouched.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_load(path: *const c_char, out: *mut *mut vp4d_world) -> vp4d_status {
    guard(|| {
        if path.is_null() {
            return Err(null("path"));
        }
        if out.is_null() {
            return Err(null("out"));
        }
        // SAFETY: path is a NUL-terminated string (caller contract).
        let path = unsafe { CStr::from_ptr(path) }.to_str().map_err(|_| invalid("path is not UTF-8".into()))?;
        let s = Scenario::load(Path::new(path))?;
        unsafe { write_world(out, s) };
        Ok(())
    })
}

/// Loads a scenario from `len` bytes of UTF-8 text in `format`
/// (`VP4D_FORMAT_*`). Relative file references (height maps) resolve
/// against the current directory. Ownership as `vp4d_world_load`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_load_from_memory(
    text: *const c_char,
    len: usize,
    format: u32,
    out: *mut *mut vp4d_world,
) -> vp4d_status {
    guard(|| {
        if text.is_null() {
            return Err(null("text"));
        }
        if out.is_null() {
            return Err(null("out"));
        }
        let format = match format {
            VP4D_FORMAT_YAML => Format::Yaml,
            VP4D_FORMAT_JSON => Format::Json,
            VP4D_FORMAT_TOML => Format::Toml,
            other => return Err(invalid(format!("format = {other}: expected VP4D_FORMAT_YAML, _JSON or _TOML"))),
        };
        // SAFETY: text points to len readable bytes (caller contract).
        let bytes = unsafe { std::slice::from_raw_parts(text as *const u8, len) };
        let text =
            std::str::from_utf8(bytes).map_err(|e| Failure(VP4D_STATUS_PARSE, format!("text is not UTF-8: {e}")))?;
        let s = Scenario::from_text(text, format, Path::new("."))?;
        unsafe { write_world(out, s) };
        Ok(())
    })
}

/// Frees a world. NULL is a no-op. No other call may use the world during
/// or after this call (engines and plans made from it stay valid: they
/// hold what they need).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_free(world: *mut vp4d_world) {
    if !world.is_null() {
        // SAFETY: world came from Box::into_raw in this module.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(unsafe { Box::from_raw(world) })));
    }
}

/// Fills `*info` (whose `struct_size` the caller set) with the world's
/// counts. Thread-safe on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_info(world: *const vp4d_world, info: *mut vp4d_world_info_t) -> vp4d_status {
    guard(|| {
        let w = unsafe { world_ref(world) }?;
        // SAFETY: a non-null info points to a caller-owned struct.
        let out = unsafe { info.as_mut() }.ok_or_else(|| null("info"))?;
        check_size(out.struct_size, std::mem::size_of::<vp4d_world_info_t>(), "vp4d_world_info_t")?;
        *out = vp4d_world_info_t {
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
        };
        Ok(())
    })
}

/// Starts a world: a height map of `nx * ny` cells (x-major:
/// `heights[i * ny + j]` is cell (x = i, y = j), metres), `cell_size`
/// metres, corner of cell (0, 0) at (`origin_x`, `origin_y`); `horizon`
/// steps of `step` seconds. The heights are copied. On success `*out` owns
/// the builder: finish it with `vp4d_world_builder_build` or free it with
/// `vp4d_world_builder_free`.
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
        if heights.is_null() {
            return Err(null("heights"));
        }
        if out.is_null() {
            return Err(null("out"));
        }
        let n = nx.checked_mul(ny).ok_or_else(|| invalid(format!("nx * ny overflows ({nx} x {ny})")))?;
        if n > 1 << 28 {
            return Err(invalid(format!("nx * ny = {n}: too many cells")));
        }
        // SAFETY: heights points to nx * ny doubles (caller contract).
        let h = unsafe { std::slice::from_raw_parts(heights, n) }.to_vec();
        let map =
            HeightMap::new(nx, ny, cell_size, DVec2::new(origin_x, origin_y), h).map_err(|e| e.at("height_map"))?;
        let b = World::builder(map, TimeGrid { horizon: horizon as usize, step }).name("built");
        // SAFETY: out is non-null.
        unsafe { *out = Box::into_raw(Box::new(vp4d_world_builder { inner: Some(b) })) };
        Ok(())
    })
}

unsafe fn builder_mut<'a>(b: *mut vp4d_world_builder) -> Result<&'a mut WorldBuilder, Failure> {
    // SAFETY: a non-null builder comes from vp4d_world_builder_new.
    let b = unsafe { b.as_mut() }.ok_or_else(|| null("builder"))?;
    b.inner.as_mut().ok_or_else(|| invalid("builder was already built".into()))
}

/// Adds an actor with `len` trajectory poses (one per step). Values are
/// checked when the world is built. The poses are copied.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_actor(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_actor_desc,
    trajectory: *const vp4d_pose2,
    len: usize,
) -> vp4d_status {
    guard(|| {
        let b = unsafe { builder_mut(builder) }?;
        // SAFETY: a non-null desc points to a caller-owned struct.
        let d = unsafe { desc.as_ref() }.ok_or_else(|| null("desc"))?;
        check_size(d.struct_size, std::mem::size_of::<vp4d_actor_desc>(), "vp4d_actor_desc")?;
        if trajectory.is_null() && len > 0 {
            return Err(null("trajectory"));
        }
        let poses = if len == 0 { &[][..] } else { unsafe { std::slice::from_raw_parts(trajectory, len) } };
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
        };
        b.add_actor(spec);
        Ok(())
    })
}

/// Adds a drone. Values are checked when the world is built.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_add_drone(
    builder: *mut vp4d_world_builder,
    desc: *const vp4d_drone_desc,
) -> vp4d_status {
    guard(|| {
        let b = unsafe { builder_mut(builder) }?;
        let d = unsafe { desc.as_ref() }.ok_or_else(|| null("desc"))?;
        check_size(d.struct_size, std::mem::size_of::<vp4d_drone_desc>(), "vp4d_drone_desc")?;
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
/// (free it afterwards); the message names the bad field on failure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_build(
    builder: *mut vp4d_world_builder,
    out: *mut *mut vp4d_world,
) -> vp4d_status {
    guard(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let b = unsafe { builder.as_mut() }.ok_or_else(|| null("builder"))?;
        let inner = b.inner.take().ok_or_else(|| invalid("builder was already built".into()))?;
        let world = inner.build()?;
        unsafe { write_world(out, Scenario { world, planner: None }) };
        Ok(())
    })
}

/// Frees a builder. NULL is a no-op.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_world_builder_free(builder: *mut vp4d_world_builder) {
    if !builder.is_null() {
        // SAFETY: builder came from Box::into_raw in this module.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(unsafe { Box::from_raw(builder) })));
    }
}
