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

/// Fills `*desc` with defaults (auto backend, caller's thread, world scale).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_desc_init(desc: *mut vp4d_coverage_desc) -> vp4d_status {
    guard(|| {
        let d = unsafe { desc.as_mut() }.ok_or_else(|| null("desc"))?;
        *d = vp4d_coverage_desc {
            struct_size: std::mem::size_of::<vp4d_coverage_desc>() as u32,
            backend: VP4D_BACKEND_AUTO,
            threads: 0,
            reserved: 0,
            render_scale: 0.0,
        };
        Ok(())
    })
}

/// Prepares `world` for queries into `*out` (free with
/// `vp4d_coverage_free`). `desc` may be NULL for the defaults. The engine
/// keeps its own copy of what it needs: the world may be freed first.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_new(
    world: *const vp4d_world,
    desc: *const vp4d_coverage_desc,
    out: *mut *mut vp4d_coverage,
) -> vp4d_status {
    guard(|| {
        let w: &World = unsafe { world_ref(world) }?;
        if out.is_null() {
            return Err(null("out"));
        }
        let mut d = vp4d_coverage_desc { struct_size: 0, backend: 0, threads: 0, reserved: 0, render_scale: 0.0 };
        if let Some(given) = unsafe { desc.as_ref() } {
            if (given.struct_size as usize) < std::mem::size_of::<vp4d_coverage_desc>() {
                return Err(invalid(format!(
                    "desc.struct_size = {}: set it to sizeof(vp4d_coverage_desc)",
                    given.struct_size
                )));
            }
            d = *given;
        }
        let render_scale = if d.render_scale == 0.0 { None } else { Some(d.render_scale) };
        let mut options = CoverageOptions { render_scale, threads: Some(d.threads as usize), ..Default::default() };
        apply_backend(d.backend, &mut options)?;
        let engine = CoverageEngine::new(w, options)?;
        let l = engine.layout();
        let faces_of = (0..l.areas.len()).map(|g| l.locate(g)).map(|(a, f)| (a as u32, f as u32)).collect();
        let cameras = w.drones().iter().map(|d| d.camera).collect();
        unsafe { *out = Box::into_raw(Box::new(vp4d_coverage { engine, cameras, faces_of })) };
        Ok(())
    })
}

/// Sets the backend, CPU renderer and GPU path of a `VP4D_BACKEND_*` value.
pub(crate) fn apply_backend(code: u32, o: &mut CoverageOptions) -> Result<(), Failure> {
    (o.backend, o.renderer, o.gpu_path) = match code {
        VP4D_BACKEND_AUTO => (Backend::Auto, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_CPU => (Backend::Cpu, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_GPU => (Backend::Gpu, Renderer::Fast, GpuPath::Compute),
        VP4D_BACKEND_CPU_REFERENCE => (Backend::Cpu, Renderer::Reference, GpuPath::Compute),
        VP4D_BACKEND_GPU_RASTER => (Backend::Gpu, Renderer::Fast, GpuPath::Raster),
        other => return Err(invalid(format!("desc.backend = {other}: expected a VP4D_BACKEND_* value"))),
    };
    Ok(())
}

/// Copies into `(buf, cap)` what answers the engine's queries, as text: `cpu`,
/// or `gpu: <adapter> (<type>, <api>)`, e.g. `gpu: llvmpipe (LLVM 15.0.6,
/// 256 bits) (Cpu, Vulkan)`. `*len` receives the size needed including the
/// NUL; BUFFER_TOO_SMALL when `cap` is less. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_backend_name(
    engine: *const vp4d_coverage,
    buf: *mut std::ffi::c_char,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        let e = unsafe { engine.as_ref() }.ok_or_else(|| null("engine"))?;
        unsafe { copy_out_str(e.engine.backend().to_string().as_bytes(), buf, cap, len) }
    })
}

/// Frees an engine. NULL is a no-op.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_coverage_free(engine: *mut vp4d_coverage) {
    if !engine.is_null() {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(unsafe { Box::from_raw(engine) })));
    }
}

fn records(e: &vp4d_coverage, img: &CoverageImage, out: &mut Vec<vp4d_face_coverage>) {
    for (g, &c) in img.raw_counts().iter().enumerate() {
        if c > 0 {
            let (actor, face) = e.faces_of[g];
            out.push(vp4d_face_coverage { actor, face, pixels: img.pixels(g), ppa: img.ppa(g) });
        }
    }
}

/// The engine and the length output every query needs.
unsafe fn engine_and_len<'a>(engine: *const vp4d_coverage, len: *mut usize) -> Result<&'a vp4d_coverage, Failure> {
    let e = unsafe { engine.as_ref() }.ok_or_else(|| null("engine"))?;
    if len.is_null() {
        return Err(null("len"));
    }
    Ok(e)
}

unsafe fn query_of(e: &vp4d_coverage, drone: u32, t: u32, pose: *const vp4d_pose) -> Result<Query, Failure> {
    let camera = *e
        .cameras
        .get(drone as usize)
        .ok_or_else(|| out_of_range(format!("drone = {drone}: the world has {} drones", e.cameras.len())))?;
    let p = unsafe { pose.as_ref() }.ok_or_else(|| null("pose"))?;
    Ok(Query { camera, pose: DronePose::new(p.x, p.y, p.z, p.yaw), t: t as usize })
}

/// The faces that drone `drone`'s camera sees at `*pose` (native
/// conventions) at step `t`: one record per face with pixels > 0, in
/// (actor, face) order, into `out` (capacity `cap`). `*len` receives the
/// number of records; BUFFER_TOO_SMALL when `cap` is less (nothing written).
/// On any other failure `*len` is left untouched. Thread-safe on a shared engine.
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
        let e = unsafe { engine_and_len(engine, len) }?;
        let q = unsafe { query_of(e, drone, t, pose) }?;
        let img = e.engine.query(&q.camera, &q.pose, q.t)?;
        let mut recs = Vec::new();
        records(e, &img, &mut recs);
        unsafe { copy_out(&recs, out, cap, len) }
    })
}

/// Many poses of one drone at once (`poses[i]` at step `steps[i]`, `n`
/// queries), in parallel on the engine's threads. Writes into `pixels` the
/// full-resolution pixel count of every face for every query: `pixels[i *
/// faces + g]` for global face `g` (faces of actor 0 first; see
/// `vp4d_world_info_t.faces`), capacity `cap` doubles; `*len` = `n * faces`,
/// reported once the drone index and pointers are checked (BUFFER_TOO_SMALL
/// before any rendering when `cap` is less).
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
        let e = unsafe { engine_and_len(engine, len) }?;
        if n > 0 && (poses.is_null() || steps.is_null()) {
            return Err(null(if poses.is_null() { "poses" } else { "steps" }));
        }
        let faces = e.faces_of.len();
        let need = n.checked_mul(faces).ok_or_else(|| invalid("n * faces overflows".into()))?;
        let (ps, ts) = if n == 0 {
            (&[][..], &[][..])
        } else {
            unsafe { (std::slice::from_raw_parts(poses, n), std::slice::from_raw_parts(steps, n)) }
        };
        let queries =
            ps.iter().zip(ts).map(|(p, &t)| unsafe { query_of(e, drone, t, p) }).collect::<Result<Vec<_>, _>>()?;
        unsafe { *len = need };
        if cap < need || (pixels.is_null() && need > 0) {
            return Err(Failure(
                VP4D_STATUS_BUFFER_TOO_SMALL,
                format!("the buffer holds {cap} values, {need} are needed"),
            ));
        }
        let images = e.engine.query_many(&queries)?;
        let values: Vec<f64> = images.iter().flat_map(|img| (0..faces).map(move |g| img.pixels(g))).collect();
        unsafe { copy_out(&values, pixels, cap, len) }
    })
}
