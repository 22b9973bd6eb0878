//! Pixel-density queries.

use super::status::*;
use super::world::{vp4d_pose, vp4d_world, world_ref};
use crate::coverage::{Backend, CoverageEngine, CoverageImage, CoverageOptions, GpuPath, Query, Renderer};
use crate::world::{Camera, DronePose, World};

/// A pixel-density engine on one world. Opaque; immutable, so one engine
/// may be queried from many threads at once.
pub struct vp4d_coverage {
    engine: CoverageEngine,
    cameras: Vec<Camera>,
    faces_of: Vec<(u32, u32)>,
    horizon: usize,
}

/// Backends for `vp4d_coverage_desc.backend` and `vp4d_plan_desc.backend`:
/// a hardware GPU if this build has the GPU backend and one is found, else
/// the CPU (software GPU adapters are never chosen automatically).
pub const VP4D_BACKEND_AUTO: u32 = 0;
/// The CPU renderer.
pub const VP4D_BACKEND_CPU: u32 = 1;
/// The GPU renderer's compute path (wgpu: Vulkan, Metal, DX12 or GL; any
/// adapter, software ones included; `VP4D_GPU_ADAPTER` picks one by name,
/// `VP4D_GPU=off` forbids the GPU). UNSUPPORTED when the library was built
/// without it or no adapter is found. Counts equal the CPU's but for rare
/// f32 rounding at edges.
pub const VP4D_BACKEND_GPU: u32 = 2;
/// The CPU reference renderer (full frame; slow, for checks).
pub const VP4D_BACKEND_CPU_REFERENCE: u32 = 3;
/// The GPU renderer's raster path (for GPUs with strong raster hardware):
/// counts within a few pixels per face of the CPU's (sub-pixel snapping).
pub const VP4D_BACKEND_GPU_RASTER: u32 = 4;

/// Options of `vp4d_coverage_new`; fill with `vp4d_coverage_desc_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_coverage_desc {
    /// `sizeof(vp4d_coverage_desc)`.
    pub struct_size: u32,
    /// `VP4D_BACKEND_*`.
    pub backend: u32,
    /// Worker threads for batches; 0 = only the caller's thread.
    pub threads: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Render scale in (0, 1]; 0 = the world's default (0.1 on GreedyPerspectives worlds).
    pub render_scale: f64,
}

/// One face's share of a view.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_face_coverage {
    /// Actor index.
    pub actor: u32,
    /// Face index within the actor.
    pub face: u32,
    /// Pixels at full camera resolution.
    pub pixels: f64,
    /// Pixels per square metre.
    pub ppa: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_coverage_desc {
    const NAME: &'static str = "vp4d_coverage_desc";
}
// What the impl above rests on: `struct_size` is a u32 at offset 0.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_coverage_desc, struct_size) == 0);
    let _: fn(&vp4d_coverage_desc) -> u32 = |d| d.struct_size;
};

fn default_desc() -> vp4d_coverage_desc {
    vp4d_coverage_desc {
        struct_size: std::mem::size_of::<vp4d_coverage_desc>() as u32,
        backend: VP4D_BACKEND_AUTO,
        threads: 0,
        reserved: 0,
        render_scale: 0.0,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: auto backend, caller's thread, world scale. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_desc_init(desc: *mut vp4d_coverage_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_coverage_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

/// Prepares `world` for queries into `*out` (owned by the caller, free
/// with `vp4d_coverage_free`). `desc` may be NULL for the defaults; it is
/// read during the call only. The engine keeps its own copy of what it
/// needs: the world may be freed first. Thread-safe on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_new(
    world: *const vp4d_world,
    desc: *const vp4d_coverage_desc,
    out: *mut *mut vp4d_coverage,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w: &World = unsafe { world_ref(world) }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // the other arguments (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `desc` is NULL or a vp4d_coverage_desc with struct_size
        // set, whole when that is large enough, unchanged during the call
        // (header rules "in" and "struct_size").
        let d = unsafe { opt_read_desc(desc, "desc", default_desc()) }?;
        let render_scale = if d.render_scale == 0.0 { None } else { Some(d.render_scale) };
        let mut options = CoverageOptions { render_scale, threads: Some(d.threads as usize), ..Default::default() };
        apply_backend(d.backend, "desc", &mut options)?;
        let engine = CoverageEngine::new(w, options)?;
        let l = engine.layout();
        let faces_of = (0..l.areas.len()).map(|g| l.locate(g)).map(|(a, f)| (a as u32, f as u32)).collect();
        let cameras = w.drones().iter().map(|d| d.camera).collect();
        let horizon = w.time().horizon;
        new_handle(out, vp4d_coverage { engine, cameras, faces_of, horizon });
        Ok(())
    })
}

/// Sets the backend, CPU renderer and GPU path of a `VP4D_BACKEND_*` value.
pub(crate) fn apply_backend(code: u32, arg: &str, o: &mut CoverageOptions) -> Result<(), Failure> {
    (o.backend, o.renderer, o.gpu_path) = match code {
        VP4D_BACKEND_AUTO => (Backend::Auto, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_CPU => (Backend::Cpu, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_GPU => (Backend::Gpu, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_CPU_REFERENCE => (Backend::Cpu, Renderer::Reference, GpuPath::Compute),
        VP4D_BACKEND_GPU_RASTER => (Backend::Gpu, Renderer::Fast, GpuPath::Raster),
        other => return Err(invalid(format!("{arg}.backend = {other}: expected a VP4D_BACKEND_* value"))),
    };
    Ok(())
}

/// Copies into `(buf, cap)` what answers the engine's queries, as text: `cpu`,
/// or `gpu: <adapter> (<type>, <api>)`, e.g. `gpu: llvmpipe (LLVM 15.0.6,
/// 256 bits) (Cpu, Vulkan)`. `*len` receives the size needed including the
/// NUL; BUFFER_TOO_SMALL when `cap` is less. `buf` is caller-owned (NULL
/// when `cap` is 0). Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_get_backend_name(
    engine: *const vp4d_coverage,
    buf: *mut std::ffi::c_char,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine handle (header rule "handle").
        let e = unsafe { ref_arg(engine, "engine") }?;
        // SAFETY: `buf` is NULL or has `cap` writable bytes, `len` is NULL or
        // a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out_str(e.engine.backend().to_string().as_bytes(), buf, cap, len) }
    })
}

/// Frees an engine. NULL is a no-op. No other call may use the engine
/// during or after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_free(engine: *mut vp4d_coverage) {
    // SAFETY: `engine` is NULL or a handle from vp4d_coverage_new that the
    // host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(engine) }
}

fn records(e: &vp4d_coverage, img: &CoverageImage, out: &mut Vec<vp4d_face_coverage>) {
    for (g, &c) in img.raw_counts().iter().enumerate() {
        if c > 0 {
            let (actor, face) = e.faces_of[g];
            out.push(vp4d_face_coverage { actor, face, pixels: img.pixels(g), ppa: img.ppa(g) });
        }
    }
}

/// Drone `drone`'s camera, OUT_OF_RANGE for a drone the world lacks.
fn camera_of(e: &vp4d_coverage, drone: u32) -> Result<Camera, Failure> {
    e.cameras
        .get(drone as usize)
        .copied()
        .ok_or_else(|| out_of_range(format!("drone = {drone}: the world has {} drones", e.cameras.len())))
}

/// Step `t` (the argument `field`), OUT_OF_RANGE beyond the horizon: like
/// a drone, a step is an index (the header's OUT_OF_RANGE).
fn step_of(e: &vp4d_coverage, t: u32, field: &str) -> Result<(), Failure> {
    if t as usize >= e.horizon {
        return Err(out_of_range(format!("{field} = {t}: beyond the horizon (steps 0..{})", e.horizon)));
    }
    Ok(())
}

/// Drone `drone`'s camera at `pose`, step `t` (the argument `field`).
fn query_of(e: &vp4d_coverage, drone: u32, t: u32, field: &str, pose: &vp4d_pose) -> Result<Query, Failure> {
    let camera = camera_of(e, drone)?;
    step_of(e, t, field)?;
    Ok(Query { camera, pose: DronePose::new(pose.x, pose.y, pose.z, pose.yaw), t: t as usize })
}

/// The faces that drone `drone`'s camera sees at `*pose` (native
/// conventions) at step `t`: one record per face with pixels > 0, in
/// (actor, face) order, into `out` (caller-owned, capacity `cap`; NULL when
/// `cap` is 0). `*len` receives the number of records; BUFFER_TOO_SMALL
/// when `cap` is less (nothing written), OUT_OF_RANGE for a drone or a step
/// the world lacks. On any other failure `*len` is left untouched.
/// Thread-safe on a shared engine.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_query(
    engine: *const vp4d_coverage,
    drone: u32,
    t: u32,
    pose: *const vp4d_pose,
    out: *mut vp4d_face_coverage,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine handle (header rule "handle").
        let e = unsafe { ref_arg(engine, "engine") }?;
        not_null(len, "len")?;
        let camera = camera_of(e, drone)?;
        step_of(e, t, "t")?;
        // SAFETY: `pose` is NULL or a vp4d_pose the host does not change
        // during the call (header rule "in").
        let p = unsafe { ref_arg(pose, "pose") }?;
        let img = e.engine.query(&camera, &DronePose::new(p.x, p.y, p.z, p.yaw), t as usize)?;
        let mut recs = Vec::new();
        records(e, &img, &mut recs);
        // SAFETY: `out` is NULL or has `cap` writable records and `len` is a
        // writable size_t, neither overlapping the other nor `pose` (header
        // rule "out").
        unsafe { copy_out(&recs, out, cap, len, "records") }
    })
}

/// Many poses of one drone at once (`poses[i]` at step `steps[i]`, `n`
/// queries; both arrays may be NULL when `n` is 0), in parallel on the
/// engine's threads. Writes into `pixels` (caller-owned, capacity `cap`
/// doubles; NULL when `cap` is 0) the full-resolution pixel count of every
/// face for every query: `pixels[i * faces + g]` for global face `g` (faces
/// of actor 0 first; see `vp4d_world_info.faces`); `*len` = `n * faces`,
/// reported once the drone index, the steps and the pointers are checked
/// (OUT_OF_RANGE names a drone or `steps[i]` the world lacks;
/// BUFFER_TOO_SMALL before any rendering when `cap` is less). Thread-safe
/// on a shared engine.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_query_batch(
    engine: *const vp4d_coverage,
    drone: u32,
    poses: *const vp4d_pose,
    steps: *const u32,
    n: usize,
    pixels: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine handle (header rule "handle").
        let e = unsafe { ref_arg(engine, "engine") }?;
        // SAFETY: `len` is NULL or a writable size_t that no other argument
        // overlaps (header rule "out").
        let len = unsafe { out_arg(len, "len") }?;
        // SAFETY: `poses` and `steps` are NULL or point to `n` elements each
        // that the host does not change during the call (header rule "in").
        let (ps, ts) = unsafe { (slice_arg(poses, n, "poses")?, slice_arg(steps, n, "steps")?) };
        let faces = e.faces_of.len();
        let need = n.checked_mul(faces).ok_or_else(|| invalid("n * faces overflows".into()))?;
        let queries = ps
            .iter()
            .zip(ts)
            .enumerate()
            .map(|(i, (p, &t))| query_of(e, drone, t, &format!("steps[{i}]"), p))
            .collect::<Result<Vec<_>, _>>()?;
        len.write(need);
        // SAFETY: `pixels` is NULL or has `cap` writable doubles, apart from
        // every other argument (header rule "out").
        let dst = unsafe { out_buf_arg(pixels, cap, need, "pixels", "values") }?;
        let images = e.engine.query_many(&queries)?;
        let values = images.iter().flat_map(|img| (0..faces).map(move |g| img.pixels(g)));
        for (d, v) in dst.iter_mut().zip(values) {
            d.write(v);
        }
        Ok(())
    })
}
