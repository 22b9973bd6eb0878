//! The wgpu backend (cargo feature `gpu`), headless on Vulkan, Metal, DX12
//! or GL (lavapipe or llvmpipe on machines without a GPU). Two paths, both
//! reading back once per batch:
//!
//! - **compute** (default, `shaders/footprint.wgsl`): one invocation per
//!   pixel of the 8 x 8 tiles under the actors' projected bounds; the pixel's
//!   ray against the actors' triangles (edge tests in eye-relative f32 with
//!   the CPU's shared-edge rule), then a march through the height map that
//!   lets a box hide the hit only where the ray crosses one of its faces past
//!   the near plane, as the CPU draws them, then an any-hit walk of a
//!   bounding volume hierarchy over the set-mesh triangles (built on the host
//!   once per engine, `Bvh`): a set triangle met from either side between
//!   the near plane and the hit hides it. Counts equal the CPU's but for
//!   f32-versus-f64 rounding at edges (1 pixel in 943,385 measured on the
//!   corpus; none in 110,000 on the mesh worlds of `tests/gpu_meshes.rs`).
//! - **raster** (`shaders/raster.wgsl`, `shaders/histogram.wgsl`): every box
//!   face, set triangle (drawn unculled: two-sided) and actor triangle drawn
//!   into the tiles of an atlas texture array (one render pass per layer),
//!   depth from each surface's plane so that coplanar faces tie as on the
//!   CPU, then histogrammed by a compute pass. Set triangles carry the
//!   occluder id and depth scaling of box faces, so an actor face lying on
//!   one goes to the occluder as on the CPU. The hardware snaps vertices to
//!   its sub-pixel grid, so centres within that step of an edge may flip: a
//!   few pixels per face, bounded in `tests/gpu.rs` and `tests/gpu_meshes.rs`.
//!
//! Both paths upload the set triangles once per engine, in the form the path
//! reads (vertices, or the hierarchy and its triangles); a world with more
//! than the adapter's buffers hold is refused with `Unsupported` (field
//! `set`). A world without set meshes binds an empty hierarchy, which the
//! compute shader skips at once.
//!
//! **Threads.** Engines on one device may be used from any number of host
//! threads. wgpu's GL backend has one context that each call locks, giving
//! up with a panic after a few seconds ("Could not lock adapter context"),
//! which a long batch on a software GL easily exceeds; a panic there, and a
//! second one in a resource's drop during the unwind, would end the host's
//! process. So on GL every use of the device (uploads, submissions, polls
//! and map reads, and the drop of every resource) runs under one lock of
//! the [`Context`], [`Context::exclusive`]; a wgpu panic inside is caught
//! there and returned as an `Unsupported` error, and no resource's drop lets
//! a panic out ([`Owned`]). Other APIs are thread-safe and are not
//! serialised; their calls are guarded the same way.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, PoisonError};

use wgpu::util::DeviceExt;

use super::backend::{BackendInfo, CoverageBackend, ViewAt};
use super::camera::View;
use super::options::{Backend, GpuPath};
use super::scene::Scene;
use crate::error::{Error, Result};

const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Id of an occluder pixel; face `g` is `FIRST_FACE + g`, background 0.
const OCCLUDER_ID: u32 = 1;
const FIRST_FACE: u32 = 2;
/// Largest atlas side we ask for (the adapter's limit may be lower).
const ATLAS_SIDE: u32 = 4096;
/// Pixels of id layers one round may use (4 bytes each, plus one depth layer).
const ROUND_PIXELS: u64 = 64 << 20;
/// Most views per submission.
const MAX_BATCH: usize = 16384;
/// Uniform offsets must be multiples of this (the WebGPU minimum's maximum).
const PARAMS_STRIDE: u64 = 256;

/// The process's GPU: one device shared by every engine.
pub(crate) struct Context {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    occluders: wgpu::RenderPipeline,
    /// Set-mesh triangles: two-sided, so drawn without culling.
    set_occluders: wgpu::RenderPipeline,
    actors: wgpu::RenderPipeline,
    histogram: wgpu::ComputePipeline,
    raster_layout: wgpu::BindGroupLayout,
    histogram_layout: wgpu::BindGroupLayout,
    footprint: wgpu::ComputePipeline,
    footprint_layout: wgpu::BindGroupLayout,
    /// Held around every use of the device where its API needs one user at
    /// a time (GL): `Some` on GL, `None` elsewhere.
    serial: Option<Mutex<()>>,
    /// Why the device can no longer be used (it was lost), once it is so.
    lost: Arc<OnceLock<String>>,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context").field("adapter", &self.info.name).field("backend", &self.info.backend).finish()
    }
}

static SHARED: OnceLock<std::result::Result<Arc<Context>, String>> = OnceLock::new();

/// Adapters, best first: hardware before software, native APIs before GL.
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let api = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (kind, api)
}

impl Context {
    /// The shared context, opened on first use. The adapter may be chosen by
    /// name with `VP4D_GPU_ADAPTER` (a case-insensitive substring) and the
    /// APIs with wgpu's `WGPU_BACKEND` (e.g. `vulkan`, `gl`); `VP4D_GPU=off`
    /// keeps the process off the GPU (no driver is loaded).
    pub fn shared() -> Result<Arc<Context>> {
        SHARED
            .get_or_init(|| Context::open().map(Arc::new))
            .as_ref()
            .map(Arc::clone)
            .map_err(|m| Error::unsupported("backend", format!("gpu: {m}")))
    }

    /// Whether the adapter is a software rasteriser.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    fn open() -> std::result::Result<Context, String> {
        if std::env::var("VP4D_GPU").is_ok_and(|v| v == "off") {
            return Err("disabled by VP4D_GPU=off".into());
        }
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let seen: Vec<String> =
            adapters.iter().map(|a| a.get_info()).map(|i| format!("{} ({:?})", i.name, i.backend)).collect();
        adapters.sort_by_key(|a| rank(&a.get_info()));
        let adapter = match std::env::var("VP4D_GPU_ADAPTER") {
            Ok(want) => {
                let want_lc = want.to_lowercase();
                adapters.into_iter().find(|a| a.get_info().name.to_lowercase().contains(&want_lc)).ok_or_else(|| {
                    format!("no adapter matches VP4D_GPU_ADAPTER={want:?}; found: [{}]", seen.join(", "))
                })?
            }
            Err(_) => adapters.into_iter().next().ok_or_else(|| {
                "no GPU adapter found (wgpu looked for Vulkan, Metal, DX12 and GL); on Linux without a GPU, \
                 Mesa's lavapipe (package mesa-vulkan-drivers) provides a software one"
                    .to_string()
            })?,
        };
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("vp4d"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            experimental_features: Default::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: Default::default(),
        }))
        .map_err(|e| format!("cannot open {}: {e}", info.name))?;
        // Errors are caught by error scopes around every use of the device;
        // anything else is reported, never a panic (the default handler
        // panics, which would end a host's process).
        device.on_uncaptured_error(Arc::new(|e| eprintln!("vp4d: GPU error: {e}")));
        let lost = Arc::new(OnceLock::new());
        let on_lost = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            let _ = on_lost.set(format!("the device was lost ({reason:?}): {message}"));
        });
        let errors = scopes(&device);
        let built = catch_unwind(AssertUnwindSafe(|| Self::build(device, queue, info.clone(), lost)))
            .map_err(|p| format!("cannot prepare {}: wgpu panicked: {}", info.name, panic_text(&*p)))?;
        check_scopes(errors).map_err(|e| format!("cannot prepare the shaders on {}: {e}", info.name))?;
        Ok(built)
    }

    fn build(
        device: wgpu::Device,
        queue: wgpu::Queue,
        info: wgpu::AdapterInfo,
        lost: Arc<OnceLock<String>>,
    ) -> Context {
        let raster = shader(&device, "raster.wgsl", include_str!("../../shaders/raster.wgsl"));
        let hist = shader(&device, "histogram.wgsl", include_str!("../../shaders/histogram.wgsl"));
        let fp = shader(&device, "footprint.wgsl", include_str!("../../shaders/footprint.wgsl"));
        let storage = |binding, visibility, read_only| {
            buffer_entry(binding, visibility, wgpu::BufferBindingType::Storage { read_only }, false, None)
        };
        let raster_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("views"),
            entries: &[storage(0, wgpu::ShaderStages::VERTEX, true), storage(1, wgpu::ShaderStages::FRAGMENT, true)],
        });
        let compute = wgpu::ShaderStages::COMPUTE;
        let histogram_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("histogram"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: compute,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Uint,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                storage(1, compute, false),
                buffer_entry(2, compute, wgpu::BufferBindingType::Uniform, true, wgpu::BufferSize::new(32)),
            ],
        });
        let raster_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raster"),
            bind_group_layouts: &[Some(&raster_layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: VERTEX_BYTES,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[
                wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x3, offset: 0, shader_location: 0 },
                wgpu::VertexAttribute { format: wgpu::VertexFormat::Uint32, offset: 12, shader_location: 1 },
                wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 16, shader_location: 2 },
            ],
        };
        let pipeline = |label: &str, cull_mode: Option<wgpu::Face>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&raster_pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &raster,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                // Actor triangles are wound counter-clockwise seen from
                // outside and culled from behind, as on the CPU; box faces
                // come with both windings (never culled); set triangles are
                // drawn unculled.
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    // Strictly nearer wins: with occluders drawn first and
                    // faces in id order, ties go as on the CPU.
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &raster,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: ID_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let occluders = pipeline("occluders", Some(wgpu::Face::Back));
        let set_occluders = pipeline("set occluders", None);
        let actors = pipeline("actors", Some(wgpu::Face::Back));
        let histogram = compute_pipeline(&device, "histogram", &histogram_layout, &hist);
        let footprint_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("footprint"),
            entries: &[
                storage(0, compute, true),
                storage(1, compute, true),
                storage(2, compute, true),
                storage(3, compute, true),
                storage(4, compute, true),
                storage(5, compute, false),
                buffer_entry(6, compute, wgpu::BufferBindingType::Uniform, false, wgpu::BufferSize::new(48)),
                storage(7, compute, true),
                storage(8, compute, true),
            ],
        });
        let footprint = compute_pipeline(&device, "footprint", &footprint_layout, &fp);
        let serial = (info.backend == wgpu::Backend::Gl).then(|| Mutex::new(()));
        Context {
            device,
            queue,
            info,
            serial,
            lost,
            occluders,
            set_occluders,
            actors,
            histogram,
            raster_layout,
            histogram_layout,
            footprint,
            footprint_layout,
        }
    }
}

impl Context {
    /// Runs `f`, which uses the device: on GL with the device to itself
    /// (waiting for other threads' calls, without a limit). A panic inside
    /// `f` (wgpu's GL backend panics where it cannot lock its context, for
    /// one) is caught and returned as `Unsupported`, as is any use of a lost
    /// device. The resources `f` makes and drops are dropped under the same
    /// lock, before it is released.
    fn exclusive<T>(&self, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let _serial = self.serialise();
        if let Some(why) = self.lost.get() {
            return Err(gpu_error(format!("{} cannot be used: {why}", self.info.name)));
        }
        match catch_unwind(AssertUnwindSafe(f)) {
            Ok(r) => r,
            Err(p) => Err(gpu_error(format!("wgpu panicked on {}: {}", self.info.name, panic_text(&*p)))),
        }
    }

    /// Drops `resources` as [`Context::exclusive`] runs a call: under the GL
    /// lock, a panic inside caught and reported (a drop must never let one
    /// out: during an unwind that ends the process).
    fn release<T>(&self, resources: T) {
        let _serial = self.serialise();
        if let Err(p) = catch_unwind(AssertUnwindSafe(move || drop(resources))) {
            eprintln!("vp4d: freeing GPU resources on {} panicked: {}", self.info.name, panic_text(&*p));
        }
    }

    /// The GL lock, where there is one. A poisoned lock is taken all the
    /// same: no panic unwinds while it is held (each holder catches them),
    /// and the device's state does not depend on it.
    fn serialise(&self) -> Option<MutexGuard<'_, ()>> {
        self.serial.as_ref().map(|m| m.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

/// The text of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// A GPU failure: `Unsupported`, field `backend`.
fn gpu_error(message: String) -> Error {
    Error::unsupported("backend", format!("gpu: {message}"))
}

/// The first error that scopes `(validation, memory)` caught, as an error.
fn check_scopes((validation, memory): (wgpu::ErrorScopeGuard, wgpu::ErrorScopeGuard)) -> Result<()> {
    // Scopes pop innermost first.
    if let Some(e) = pollster::block_on(memory.pop()) {
        return Err(gpu_error(e.to_string()));
    }
    if let Some(e) = pollster::block_on(validation.pop()) {
        return Err(gpu_error(e.to_string()));
    }
    Ok(())
}

/// Error scopes for validation errors and running out of memory, in the
/// order [`check_scopes`] takes them.
fn scopes(d: &wgpu::Device) -> (wgpu::ErrorScopeGuard, wgpu::ErrorScopeGuard) {
    let validation = d.push_error_scope(wgpu::ErrorFilter::Validation);
    let memory = d.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    (validation, memory)
}

/// A wgpu resource whose drop never lets a panic out: wgpu's GL backend
/// may panic while freeing one, and a panic in a drop during an unwind
/// aborts the process. Dropped only inside [`Context::exclusive`] or
/// [`Context::release`] (so under the GL lock).
struct Owned<T>(Option<T>);

impl<T> Owned<T> {
    fn new(value: T) -> Owned<T> {
        Owned(Some(value))
    }
}

impl<T> std::ops::Deref for Owned<T> {
    type Target = T;
    fn deref(&self) -> &T {
        // Only the drop takes the value.
        self.0.as_ref().expect("an Owned resource is present until dropped")
    }
}

impl<T> Drop for Owned<T> {
    fn drop(&mut self) {
        if let Some(value) = self.0.take()
            && let Err(p) = catch_unwind(AssertUnwindSafe(move || drop(value)))
        {
            eprintln!("vp4d: freeing a GPU resource panicked: {}", panic_text(&*p));
        }
    }
}

impl<T: std::fmt::Debug> std::fmt::Debug for Owned<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// A WGSL module: `camera.wgsl` and then `source`.
fn shader(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    let text = format!("{}\n{source}", include_str!("../../shaders/camera.wgsl"));
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(text.into()),
    })
}

/// A compute pipeline of one bind group.
fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        })),
        module,
        entry_point: Some(label),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A buffer binding of a bind group layout.
fn buffer_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
    has_dynamic_offset: bool,
    min_binding_size: Option<wgpu::BufferSize>,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset, min_binding_size },
        count: None,
    }
}

/// The atlas of one batch shape: `layers` layers of `cols x rows` tiles.
#[derive(Debug)]
struct Targets {
    shape: Shape,
    layer_views: Vec<Owned<wgpu::TextureView>>,
    array_view: Owned<wgpu::TextureView>,
    depth: Owned<wgpu::TextureView>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shape {
    tile: (u32, u32),
    cols: u32,
    rows: u32,
    layers: u32,
}

impl Shape {
    fn per_layer(&self) -> usize {
        (self.cols * self.rows) as usize
    }

    /// Top-left pixel of tile `slot` of a layer.
    fn origin(&self, slot: usize) -> (u32, u32) {
        ((slot as u32 % self.cols) * self.tile.0, (slot as u32 / self.cols) * self.tile.1)
    }

    fn size(&self) -> (u32, u32) {
        (self.cols * self.tile.0, self.rows * self.tile.1)
    }
}

/// One world's geometry on the GPU, in the form its path reads.
#[derive(Debug)]
pub(crate) struct GpuBackend {
    ctx: Arc<Context>,
    scene: Arc<Scene>,
    /// Always `Some` but in the drop, which frees it under the GL lock.
    data: Option<SceneData>,
}

impl Drop for GpuBackend {
    fn drop(&mut self) {
        self.ctx.release(self.data.take());
    }
}

#[derive(Debug)]
enum SceneData {
    Raster(RasterScene),
    Compute(ComputeScene),
}

/// The raster path's vertices and its reusable atlas.
#[derive(Debug)]
struct RasterScene {
    vertices: Option<Owned<wgpu::Buffer>>,
    /// Vertex range of the height map's box faces.
    occluders: std::ops::Range<u32>,
    /// Vertex range of the set-mesh triangles (one winding each: drawn
    /// unculled).
    set: std::ops::Range<u32>,
    /// Vertex range of step `t`'s actor triangles: `steps[t]..steps[t + 1]`.
    steps: Vec<u32>,
    targets: Mutex<Option<Targets>>,
}

/// The compute path's triangles (64 bytes each), their ranges per step and
/// actor, the cell heights, and the set triangles (64 bytes each, in the
/// order of their bounding volume hierarchy's leaves) with its nodes (32
/// bytes each; none on a world without set meshes).
#[derive(Debug)]
struct ComputeScene {
    triangles: Owned<wgpu::Buffer>,
    ranges: Owned<wgpu::Buffer>,
    heights: Owned<wgpu::Buffer>,
    set_nodes: Owned<wgpu::Buffer>,
    set_tris: Owned<wgpu::Buffer>,
    node_count: u32,
}

/// A vertex: position, id, its surface's plane `n . p = d` (n, d).
const VERTEX_BYTES: u64 = 32;

fn push(bytes: &mut Vec<u8>, p: glam::DVec3, id: u32, plane: [f64; 4]) {
    for c in [p.x, p.y, p.z] {
        bytes.extend_from_slice(&(c as f32).to_le_bytes());
    }
    bytes.extend_from_slice(&id.to_le_bytes());
    for c in plane {
        bytes.extend_from_slice(&(c as f32).to_le_bytes());
    }
}

/// The plane of a triangle, unit normal outward (counter-clockwise seen
/// from outside): exact for axis-aligned faces, so that coplanar ones tie.
fn plane_of(v: &[glam::DVec3; 3]) -> [f64; 4] {
    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
    [n.x, n.y, n.z, n.dot(v[0])]
}

/// The `Camera` of `shaders/camera.wgsl` for view `v` at step `t`, its tile
/// at `origin` (raster path).
fn camera_block(v: &View, t: usize, origin: (u32, u32), out: &mut Vec<u8>) {
    let k = v.near / (1.0 - v.near / v.far);
    let vec4 = |a: glam::DVec3, w: f64| [a.x as f32, a.y as f32, a.z as f32, w as f32];
    let block = [
        vec4(v.eye, 1.0),
        vec4(v.right, 0.0),
        vec4(v.down, 0.0),
        vec4(v.forward, 0.0),
        [v.focal as f32, v.principal.x as f32, v.principal.y as f32, v.near as f32],
        [v.far as f32, k as f32, (k / v.far) as f32, OCCLUDER_DEPTH_FACTOR as f32],
        [origin.0 as f32, origin.1 as f32, f32::from_bits(t as u32), 0.0],
    ];
    for c in block.iter().flatten() {
        out.extend_from_slice(&c.to_le_bytes());
    }
}

/// An occluder's depth is scaled by this before the test: a wall wins over
/// an actor face lying on it, as equal keys go to occluders on the CPU.
const OCCLUDER_DEPTH_FACTOR: f64 = 1.0 + 1.0 / (1u64 << 21) as f64;

impl GpuBackend {
    /// Uploads `scene` for `path`; `Unsupported` when its set meshes need
    /// larger buffers than the adapter allows.
    pub fn new(scene: &Arc<Scene>, ctx: Arc<Context>, path: GpuPath) -> Result<GpuBackend> {
        let n = scene.set_tris.len() as u64;
        let limits = ctx.device.limits();
        let (need, limit, what) = match path {
            GpuPath::Raster => (n * 3 * VERTEX_BYTES, limits.max_buffer_size, "buffers"),
            GpuPath::Compute => (n * 64, limits.max_storage_buffer_binding_size, "storage bindings"),
        };
        if need > limit {
            return Err(Error::unsupported(
                "set",
                format!(
                    "gpu ({path:?} path): {n} set triangles need {need} bytes, but {} allows {what} of at most \
                     {limit} bytes",
                    ctx.info.name
                ),
            ));
        }
        // The upload, its errors caught; what it made is freed under the
        // GL lock however it ends.
        let data = ctx.exclusive(|| {
            let errors = scopes(&ctx.device);
            let data = match path {
                GpuPath::Raster => SceneData::Raster(RasterScene::new(scene, &ctx)),
                GpuPath::Compute => SceneData::Compute(ComputeScene::new(scene, &ctx)),
            };
            check_scopes(errors).map(|()| data)
        })?;
        Ok(GpuBackend { ctx, scene: scene.clone(), data: Some(data) })
    }
}

impl RasterScene {
    /// Every box face from both sides (culling keeps the ones facing the
    /// camera: a box without back-face culling, as the CPU renderer draws),
    /// then every step's actor triangles.
    fn new(scene: &Scene, ctx: &Context) -> RasterScene {
        let mut bytes = Vec::new();
        let mut n = 0u32;
        let mut quad = |bytes: &mut Vec<u8>, q: [glam::DVec3; 4]| {
            let plane = plane_of(&[q[0], q[1], q[2]]);
            for k in [0, 1, 2, 0, 2, 3] {
                push(bytes, q[k], OCCLUDER_ID, plane);
            }
            n += 6;
        };
        for c in &scene.cells {
            let (x0, y0, x1, y1, h) = (c.lo.x, c.lo.y, c.hi.x, c.hi.y, c.h);
            let p = glam::DVec3::new;
            for q in [
                [p(x0, y0, h), p(x1, y0, h), p(x1, y1, h), p(x0, y1, h)],
                [p(x1, y0, 0.0), p(x1, y1, 0.0), p(x1, y1, h), p(x1, y0, h)],
                [p(x0, y1, 0.0), p(x0, y0, 0.0), p(x0, y0, h), p(x0, y1, h)],
                [p(x1, y1, 0.0), p(x0, y1, 0.0), p(x0, y1, h), p(x1, y1, h)],
                [p(x0, y0, 0.0), p(x1, y0, 0.0), p(x1, y0, h), p(x0, y0, h)],
                [p(x0, y0, 0.0), p(x0, y1, 0.0), p(x1, y1, 0.0), p(x1, y0, 0.0)],
            ] {
                // Both sides: a box is drawn without culling, as the CPU
                // draws it when the eye is at it (elsewhere its back faces
                // lie behind its front faces).
                quad(&mut bytes, q);
                quad(&mut bytes, [q[3], q[2], q[1], q[0]]);
            }
        }
        let occluders = 0..n;
        for v in &scene.set_tris {
            let plane = plane_of(v);
            for p in v {
                push(&mut bytes, *p, OCCLUDER_ID, plane);
            }
            n += 3;
        }
        let set = occluders.end..n;
        let mut steps = vec![n];
        for step in &scene.steps {
            for tri in &step.tris {
                let plane = plane_of(&tri.v);
                for v in tri.v {
                    push(&mut bytes, v, FIRST_FACE + tri.face, plane);
                }
                n += 3;
            }
            steps.push(n);
        }
        let vertices = (!bytes.is_empty()).then(|| {
            Owned::new(ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene"),
                contents: &bytes,
                usage: wgpu::BufferUsages::VERTEX,
            }))
        });
        RasterScene { vertices, occluders, set, steps, targets: Mutex::new(None) }
    }
}

impl ComputeScene {
    fn new(scene: &Scene, ctx: &Context) -> ComputeScene {
        let (mut tris, mut ranges) = (Vec::new(), Vec::new());
        let mut first = 0u32;
        for step in &scene.steps {
            for tri in &step.tris {
                for v in tri.v {
                    for c in [v.x as f32, v.y as f32, v.z as f32] {
                        tris.extend_from_slice(&c.to_le_bytes());
                    }
                    tris.extend_from_slice(&tri.face.to_le_bytes());
                }
                for c in plane_of(&tri.v) {
                    tris.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            for b in &step.actors {
                ranges.extend_from_slice(&(first + b.start as u32).to_le_bytes());
                ranges.extend_from_slice(&((b.end - b.start) as u32).to_le_bytes());
            }
            first += step.tris.len() as u32;
        }
        let mut heights = Vec::with_capacity(scene.grid.len() * 4);
        for cell in &scene.grid {
            heights.extend_from_slice(&cell.map_or(0.0f32, |c| c.h as f32).to_le_bytes());
        }
        let storage = |label, mut bytes: Vec<u8>| {
            // Never empty, and at least one element of the largest struct
            // (a bound buffer must hold one).
            bytes.resize(bytes.len().max(64), 0);
            Owned::new(ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &bytes,
                usage: wgpu::BufferUsages::STORAGE,
            }))
        };
        let bvh = Bvh::new(&scene.set_tris);
        let mut set_tris = Vec::with_capacity(bvh.order.len() * 64);
        for &k in &bvh.order {
            let v = &scene.set_tris[k as usize];
            for p in v {
                for c in [p.x as f32, p.y as f32, p.z as f32, 0.0] {
                    set_tris.extend_from_slice(&c.to_le_bytes());
                }
            }
            for c in plane_of(v) {
                set_tris.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        let node_count = bvh.nodes.len() as u32;
        ComputeScene {
            triangles: storage("triangles", tris),
            ranges: storage("ranges", ranges),
            heights: storage("heights", heights),
            set_nodes: storage("set nodes", bvh.nodes.iter().flatten().flat_map(|w| w.to_le_bytes()).collect()),
            set_tris: storage("set triangles", set_tris),
            node_count,
        }
    }
}

/// Most set triangles in a leaf of the hierarchy.
const LEAF_SIZE: usize = 4;
/// Deepest hierarchy `footprint.wgsl`'s traversal stack holds (it needs
/// one entry per level, plus one).
const MAX_BVH_DEPTH: usize = 30;

/// A bounding volume hierarchy over the set triangles for the compute
/// path's any-hit ray queries, built once per engine: median splits along
/// the longest axis of the centroids' bounds (deterministic, depth
/// `log2(n / LEAF_SIZE)` whatever the input). Node `i` is
/// `[lo.x, lo.y, lo.z, a, hi.x, hi.y, hi.z, count]` (a and count as u32
/// bits): a leaf when `count > 0`, holding triangles `a..a + count` of
/// `order`; otherwise its children are `i + 1` and `a`.
#[derive(Debug)]
struct Bvh {
    nodes: Vec<[f32; 8]>,
    /// Set triangle indices in leaf order.
    order: Vec<u32>,
}

impl Bvh {
    fn new(tris: &[[glam::DVec3; 3]]) -> Bvh {
        let mut bvh = Bvh { nodes: Vec::new(), order: (0..tris.len() as u32).collect() };
        if tris.is_empty() {
            return bvh;
        }
        let centroids: Vec<glam::DVec3> = tris.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        // Boxes are widened so that f32 rounding of the boxes, the eye and
        // the slab test never drops a triangle the exact ray meets: a few
        // micrometres on a kilometre-sized set, which costs nothing.
        let scale = tris.iter().flatten().fold(1.0f64, |m, p| m.max(p.abs().max_element()));
        let pad = 1e-5 * scale;
        let mut order = std::mem::take(&mut bvh.order);
        let depth = bvh.build(tris, &centroids, &mut order, 0, pad);
        debug_assert!(depth <= MAX_BVH_DEPTH, "depth {depth}");
        bvh.order = order;
        bvh
    }

    /// Appends the subtree over `idx` (which starts at `first` of the
    /// order); returns its depth.
    fn build(
        &mut self,
        tris: &[[glam::DVec3; 3]],
        centroids: &[glam::DVec3],
        idx: &mut [u32],
        first: usize,
        pad: f64,
    ) -> usize {
        let (mut lo, mut hi) = (glam::DVec3::splat(f64::INFINITY), glam::DVec3::splat(f64::NEG_INFINITY));
        let (mut clo, mut chi) = (lo, hi);
        for &k in idx.iter() {
            for p in tris[k as usize] {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            clo = clo.min(centroids[k as usize]);
            chi = chi.max(centroids[k as usize]);
        }
        let (lo, hi) = (lo - pad, hi + pad);
        let node = self.nodes.len();
        let leaf = idx.len() <= LEAF_SIZE;
        let (a, count) = if leaf { (first as u32, idx.len() as u32) } else { (0, 0) };
        self.nodes.push([
            lo.x as f32,
            lo.y as f32,
            lo.z as f32,
            f32::from_bits(a),
            hi.x as f32,
            hi.y as f32,
            hi.z as f32,
            f32::from_bits(count),
        ]);
        if leaf {
            return 1;
        }
        let extent = chi - clo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = idx.len() / 2;
        // Ties broken by index: the same hierarchy on every run.
        idx.select_nth_unstable_by(mid, |&p, &q| {
            centroids[p as usize][axis].total_cmp(&centroids[q as usize][axis]).then(p.cmp(&q))
        });
        let (left, right) = idx.split_at_mut(mid);
        let dl = self.build(tris, centroids, left, first, pad);
        self.nodes[node][3] = f32::from_bits(self.nodes.len() as u32);
        let dr = self.build(tris, centroids, right, first + mid, pad);
        1 + dl.max(dr)
    }
}

impl GpuBackend {
    /// The atlas shape for `n` views of at most `tile` pixels: no larger than
    /// the batch needs (a render pass clears all of it).
    fn shape(&self, tile: (u32, u32), n: usize) -> Result<Shape> {
        let limits = self.ctx.device.limits();
        let max = limits.max_texture_dimension_2d;
        if tile.0 > max || tile.1 > max {
            return Err(Error::unsupported(
                "render_scale",
                format!("views of {} x {} px exceed the adapter's {max} px textures", tile.0, tile.1),
            ));
        }
        let side = ATLAS_SIDE.min(max);
        let cols_max = (side / tile.0).max(1);
        let rows_max = (side / tile.1).max(1);
        let n = n as u64;
        let cols = (cols_max as u64).min(n) as u32;
        let rows = (rows_max as u64).min(n.div_ceil(cols as u64)) as u32;
        let per_layer = (cols * rows) as u64;
        let layer_px = per_layer * (tile.0 * tile.1) as u64;
        let layers_max = (ROUND_PIXELS / layer_px).clamp(1, limits.max_texture_array_layers as u64);
        // At least two layers: GL makes a one-layer texture a plain 2D one,
        // which the histogram's array binding then does not see.
        let layers = layers_max.min(n.div_ceil(per_layer)).max(2) as u32;
        Ok(Shape { tile, cols, rows, layers })
    }

    fn targets(&self, shape: Shape) -> Targets {
        let (w, h) = shape.size();
        let d = &self.ctx.device;
        let ids = Owned::new(d.create_texture(&wgpu::TextureDescriptor {
            label: Some("face ids"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: shape.layers },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: ID_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        }));
        let depth = Owned::new(d.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        }));
        let layer_views = (0..shape.layers)
            .map(|l| {
                Owned::new(ids.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: l,
                    array_layer_count: Some(1),
                    ..Default::default()
                }))
            })
            .collect();
        let array_view = Owned::new(ids.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        }));
        Targets { shape, layer_views, array_view, depth: Owned::new(depth.create_view(&Default::default())) }
    }

    fn raster_batch(&self, rs: &RasterScene, views: &[ViewAt], counts: &mut [u32]) -> Result<()> {
        let faces = self.scene.face_count;
        let tile = views.iter().fold((1, 1), |(w, h), v| (w.max(v.view.width), h.max(v.view.height)));
        let shape = self.shape(tile, views.len())?;
        let mut guard = rs.targets.lock().unwrap_or_else(|p| p.into_inner());
        if guard.as_ref().is_none_or(|t| t.shape != shape) {
            *guard = Some(self.targets(shape));
        }
        let targets = guard.as_ref().expect("just made");
        let ctx = &self.ctx;
        let d = &ctx.device;
        let errors = scopes(d);

        let mut rows = Vec::with_capacity(views.len() * 64);
        for v in views {
            for r in clip_rows(&v.view) {
                for c in r {
                    rows.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
        }
        let matrices = Owned::new(d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view matrices"),
            contents: &rows,
            usage: wgpu::BufferUsages::STORAGE,
        }));
        let per_round = shape.per_layer() * shape.layers as usize;
        let mut cams = Vec::with_capacity(views.len() * 112);
        for (k, v) in views.iter().enumerate() {
            camera_block(&v.view, v.t, shape.origin(k % shape.per_layer()), &mut cams);
        }
        let cameras = Owned::new(d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view cameras"),
            contents: &cams,
            usage: wgpu::BufferUsages::STORAGE,
        }));
        let (totals, count_bytes) = self.counts_buffer(views.len());
        let rounds = views.len().div_ceil(per_round);
        let mut params = vec![0u8; rounds * PARAMS_STRIDE as usize];
        for r in 0..rounds {
            let p = [
                shape.tile.0,
                shape.tile.1,
                shape.cols,
                shape.per_layer() as u32,
                faces as u32,
                (r * per_round) as u32,
                views.len() as u32,
                0,
            ];
            for (k, x) in p.iter().enumerate() {
                let o = r * PARAMS_STRIDE as usize + 4 * k;
                params[o..o + 4].copy_from_slice(&x.to_le_bytes());
            }
        }
        let params = Owned::new(d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("histogram params"),
            contents: &params,
            usage: wgpu::BufferUsages::UNIFORM,
        }));
        let raster_group = Owned::new(d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("views"),
            layout: &ctx.raster_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: matrices.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: cameras.as_entire_binding() },
            ],
        }));
        let histogram_group = Owned::new(d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("histogram"),
            layout: &ctx.histogram_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&targets.array_view) },
                wgpu::BindGroupEntry { binding: 1, resource: totals.as_entire_binding() },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &params,
                        offset: 0,
                        size: wgpu::BufferSize::new(32),
                    }),
                },
            ],
        }));

        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("coverage batch") });
        let (aw, ah) = shape.size();
        for r in 0..rounds {
            let first = r * per_round;
            let in_round = &views[first..views.len().min(first + per_round)];
            let layers = in_round.len().div_ceil(shape.per_layer());
            for (l, layer) in in_round.chunks(shape.per_layer()).enumerate() {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("face ids"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &targets.layer_views[l],
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &targets.depth,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                let Some(vertices) = &rs.vertices else { continue };
                pass.set_bind_group(0, &*raster_group, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                // All occluders first (boxes, set triangles), then all
                // actors: tiles are disjoint, and within a tile the order is
                // the tie rule's.
                for (pipeline, actors, set) in
                    [(&ctx.occluders, false, false), (&ctx.set_occluders, false, true), (&ctx.actors, true, false)]
                {
                    if set && rs.set.is_empty() {
                        continue;
                    }
                    pass.set_pipeline(pipeline);
                    for (slot, v) in layer.iter().enumerate() {
                        let range = match (actors, set) {
                            (true, _) => rs.steps[v.t]..rs.steps[v.t + 1],
                            (false, true) => rs.set.clone(),
                            (false, false) => rs.occluders.clone(),
                        };
                        if range.is_empty() || self.scene.eye_inside_occluder(v.view.eye) {
                            continue;
                        }
                        let (x, y) = shape.origin(slot);
                        let (w, h) = (v.view.width, v.view.height);
                        pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
                        pass.set_scissor_rect(x, y, w, h);
                        let k = (first + l * shape.per_layer() + slot) as u32;
                        pass.draw(range, k..k + 1);
                    }
                }
            }
            let mut pass = enc
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("histogram"), timestamp_writes: None });
            pass.set_pipeline(&ctx.histogram);
            pass.set_bind_group(0, &*histogram_group, &[(r as u64 * PARAMS_STRIDE) as u32]);
            pass.dispatch_workgroups(aw.div_ceil(16), ah.div_ceil(16), layers as u32);
        }
        self.read_back(enc, &totals, count_bytes, counts, errors)
    }
}

impl GpuBackend {
    /// Pixel rectangles `[x0, x1) x [y0, y1)` holding each actor's
    /// projection at step `t` (conservative: its bounding box), `None` for
    /// an actor that cannot be seen.
    fn footprints(&self, v: &View, t: usize, out: &mut Vec<Option<[u32; 4]>>) {
        out.clear();
        let (w, h) = (v.width as f64, v.height as f64);
        for b in &self.scene.steps[t].actors {
            let pts: [glam::DVec3; 8] = std::array::from_fn(|k| {
                let dx = if k & 1 == 0 { -b.radius } else { b.radius };
                let dy = if k & 2 == 0 { -b.radius } else { b.radius };
                let z = if k & 4 == 0 { b.bottom } else { b.top };
                v.to_camera(glam::DVec3::new(b.center.x + dx, b.center.y + dy, z))
            });
            if pts.iter().all(|p| p.z < v.near) || pts.iter().all(|p| p.z > v.far) {
                out.push(None);
                continue;
            }
            let (lo, hi) = if pts.iter().any(|p| p.z < v.near) {
                // Crossing the near plane: its projection is unbounded.
                (glam::DVec2::ZERO, glam::DVec2::new(w, h))
            } else {
                pts.iter()
                    .map(|&p| v.project(p))
                    .fold((glam::DVec2::splat(f64::INFINITY), glam::DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), s| {
                        (lo.min(s), hi.max(s))
                    })
            };
            let x0 = (lo.x - 1.0).floor().clamp(0.0, w) as u32;
            let y0 = (lo.y - 1.0).floor().clamp(0.0, h) as u32;
            let x1 = (hi.x + 1.0).ceil().clamp(0.0, w) as u32;
            let y1 = (hi.y + 1.0).ceil().clamp(0.0, h) as u32;
            out.push((x0 < x1 && y0 < y1).then_some([x0, y0, x1, y1]));
        }
    }

    /// The compute-only path: only the actors' footprints, no rasteriser.
    fn footprint_batch(&self, c: &ComputeScene, views: &[ViewAt], counts: &mut [u32]) -> Result<()> {
        const TILE: u32 = 8;
        const ROW: u32 = 65535;
        let faces = self.scene.face_count;
        let ctx = &self.ctx;
        let d = &ctx.device;
        let mut cams = Vec::with_capacity(views.len() * 112);
        let mut tiles = Vec::new();
        let mut n_tiles = 0u32;
        let mut rects = Vec::new();
        for (k, v) in views.iter().enumerate() {
            let view = &v.view;
            camera_block(view, v.t, (0, 0), &mut cams);
            if self.scene.eye_inside_occluder(view.eye) {
                continue;
            }
            self.footprints(view, v.t, &mut rects);
            let Some([x0, y0, x1, y1]) = rects
                .iter()
                .flatten()
                .copied()
                .reduce(|a, b| [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])])
            else {
                continue;
            };
            // Only the tiles under some actor, each with the actors to test.
            for ty in (y0..y1).step_by(TILE as usize) {
                for tx in (x0..x1).step_by(TILE as usize) {
                    let mut mask = 0u32;
                    for (a, r) in rects.iter().enumerate() {
                        if let Some(r) = r
                            && tx < r[2]
                            && tx + TILE > r[0]
                            && ty < r[3]
                            && ty + TILE > r[1]
                        {
                            mask |= 1 << a.min(31);
                        }
                    }
                    if mask == 0 {
                        continue;
                    }
                    for c in [k as u32, tx | (ty << 16), x1 | (y1 << 16), mask] {
                        tiles.extend_from_slice(&c.to_le_bytes());
                    }
                    n_tiles += 1;
                }
            }
        }
        if n_tiles == 0 {
            counts.fill(0);
            return Ok(());
        }
        let errors = scopes(d);
        let buffer = |label, bytes: &[u8], usage| {
            Owned::new(d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            }))
        };
        let cameras = buffer("cameras", &cams, wgpu::BufferUsages::STORAGE);
        let tile_buf = buffer("tiles", &tiles, wgpu::BufferUsages::STORAGE);
        let m = self.scene.origin;
        let mut params = Vec::with_capacity(32);
        for c in [self.scene.nx as u32, self.scene.ny as u32, faces as u32, n_tiles] {
            params.extend_from_slice(&c.to_le_bytes());
        }
        for c in [m.x as f32, m.y as f32, self.scene.cell_size as f32] {
            params.extend_from_slice(&c.to_le_bytes());
        }
        params.extend_from_slice(&ROW.to_le_bytes());
        for x in [self.scene.steps.first().map_or(0, |s| s.actors.len()) as u32, c.node_count, 0, 0] {
            params.extend_from_slice(&x.to_le_bytes());
        }
        let params = buffer("footprint params", &params, wgpu::BufferUsages::UNIFORM);
        let (totals, count_bytes) = self.counts_buffer(views.len());
        let group = Owned::new(d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("footprint"),
            layout: &ctx.footprint_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: cameras.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: tile_buf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: c.triangles.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: c.ranges.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: c.heights.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: totals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 6, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 7, resource: c.set_nodes.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 8, resource: c.set_tris.as_entire_binding() },
            ],
        }));
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("footprint batch") });
        {
            let mut pass = enc
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("footprint"), timestamp_writes: None });
            pass.set_pipeline(&ctx.footprint);
            pass.set_bind_group(0, &*group, &[]);
            pass.dispatch_workgroups(n_tiles.min(ROW), n_tiles.div_ceil(ROW), 1);
        }
        self.read_back(enc, &totals, count_bytes, counts, errors)
    }

    /// The zeroed per-view, per-face counts of a batch of `n` views, and its size.
    fn counts_buffer(&self, n: usize) -> (Owned<wgpu::Buffer>, u64) {
        let bytes = (n * self.scene.face_count * 4) as u64;
        let buffer = Owned::new(self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("counts"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        }));
        (buffer, bytes)
    }

    /// Copies `totals` out, submits `enc`, waits, checks the error scopes
    /// and writes the counts.
    fn read_back(
        &self,
        mut enc: wgpu::CommandEncoder,
        totals: &wgpu::Buffer,
        bytes: u64,
        counts: &mut [u32],
        errors: (wgpu::ErrorScopeGuard, wgpu::ErrorScopeGuard),
    ) -> Result<()> {
        let d = &self.ctx.device;
        let readback = Owned::new(d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
        enc.copy_buffer_to_buffer(totals, 0, &readback, 0, bytes);
        self.ctx.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        readback.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        d.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| gpu_error(e.to_string()))?;
        check_scopes(errors)?;
        rx.recv().map_err(|e| gpu_error(e.to_string()))?.map_err(|e| gpu_error(e.to_string()))?;
        let data = Owned::new(readback.slice(..).get_mapped_range().map_err(|e| gpu_error(e.to_string()))?);
        for (c, b) in counts.iter_mut().zip(data.chunks_exact(4)) {
            *c = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        Ok(())
    }
}

/// Rows of the world-to-clip matrix of `v` (computed in f64): x and y map
/// the image (pixel centres at +0.5, y down) to the viewport, depth is
/// `near k (1/z - 1/far)` with `k = 1 / (1 - near/far)`: 1 at the near
/// plane, 0 at the far one, and affine in inverse depth as the CPU's key.
fn clip_rows(v: &View) -> [[f64; 4]; 4] {
    let plane = |axis: glam::DVec3| [axis.x, axis.y, axis.z, -axis.dot(v.eye)];
    let (xc, yc, zc) = (plane(v.right), plane(v.down), plane(v.forward));
    let (w, h) = (v.width as f64, v.height as f64);
    let (sx, ox) = (2.0 * v.focal / w, 2.0 * v.principal.x / w - 1.0);
    let (sy, oy) = (-2.0 * v.focal / h, 1.0 - 2.0 * v.principal.y / h);
    let k = v.near / (1.0 - v.near / v.far);
    let mut rows = [[0.0; 4]; 4];
    for i in 0..4 {
        rows[0][i] = sx * xc[i] + ox * zc[i];
        rows[1][i] = sy * yc[i] + oy * zc[i];
        rows[2][i] = -k / v.far * zc[i];
        rows[3][i] = zc[i];
    }
    rows[2][3] += k;
    rows
}

impl CoverageBackend for GpuBackend {
    fn info(&self) -> BackendInfo {
        let i = &self.ctx.info;
        BackendInfo {
            backend: Backend::Gpu,
            adapter: Some(i.name.clone()),
            device_type: Some(format!("{:?}", i.device_type)),
            api: Some(format!("{:?}", i.backend)),
        }
    }

    fn count(&self, views: &[ViewAt], counts: &mut [u32]) -> Result<()> {
        let faces = self.scene.face_count;
        if faces == 0 || views.is_empty() {
            return Ok(());
        }
        let limits = self.ctx.device.limits();
        let by_storage = (limits.max_storage_buffer_binding_size / (64 * faces as u64)).max(1) as usize;
        let per_batch = MAX_BATCH.min(by_storage);
        let data = self.data.as_ref().expect("an engine's data is present until it is dropped");
        for (v, c) in views.chunks(per_batch).zip(counts.chunks_mut(per_batch * faces)) {
            // One batch at a time with the device (on GL), each batch's
            // resources freed before the next one's turn.
            self.ctx.exclusive(|| match data {
                SceneData::Raster(r) => self.raster_batch(r, v, c),
                SceneData::Compute(s) => self.footprint_batch(s, v, c),
            })?;
        }
        Ok(())
    }
}
