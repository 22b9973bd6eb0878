//! Occlusion-aware pixel-density queries (thesis 3.4.3, 3.5.1): how many
//! pixels of each actor face a camera at a pose sees at a time step, through
//! the height map's boxes, the set meshes' triangles and the other actors,
//! and the pixel density
//! PPA = pixels / face area (px/m²).
//!
//! Two renderers share one rasteriser (`raster.rs`): the **reference**
//! draws every occluding cell, set triangle and actor triangle into a
//! full-frame z-buffer (simple, kept as the test oracle), the **fast** path
//! (the default) works only inside the actors' projected footprints and draws
//! only the cells and set triangles (found through a tree, `bvh.rs`) that can
//! stand between the camera and an actor. Both give identical counts.
//!
//! Counts are reported at full resolution: rendering at `render_scale` s,
//! every render pixel stands for 1/s² camera pixels.

mod backend;
mod bvh;
mod camera;
#[cfg(feature = "gpu")]
mod gpu;
mod options;
mod raster;
mod render;
mod scene;

pub use backend::BackendInfo;
pub use camera::{DEFAULT_FAR, DEFAULT_NEAR, View};
pub use options::{Backend, CoverageOptions, GpuPath, Renderer};
pub use render::{BACKGROUND, OCCLUDER};

use std::mem::size_of;
use std::sync::Arc;

use backend::{CoverageBackend, CpuBackend, ViewAt};
use options::Threads;

use crate::budget::Estimate;
use crate::error::{Error, Result};
use crate::world::{Camera, DronePose, World, check};

/// Face indexing shared by all images of an engine.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceLayout {
    /// `offsets[a]..offsets[a + 1]` are actor `a`'s global face indices.
    pub offsets: Vec<usize>,
    /// Area of every face, m², by global index.
    pub areas: Vec<f64>,
}

impl FaceLayout {
    /// The layout of a world's faces (their areas at step 0).
    pub fn new(world: &World) -> FaceLayout {
        FaceLayout::at(world, 0)
    }

    /// The layout of a world's faces with their areas at step `t` (a
    /// deforming actor's faces change area with its pose).
    pub fn at(world: &World, t: usize) -> FaceLayout {
        let mut offsets = vec![0];
        let mut areas = Vec::new();
        for a in world.actors() {
            areas.extend((0..a.faces().len()).map(|f| a.face_area(f, t)));
            offsets.push(areas.len());
        }
        FaceLayout { offsets, areas }
    }

    /// `(actor, face)` of a global face index.
    pub fn locate(&self, global: usize) -> (usize, usize) {
        let a = self.offsets.partition_point(|&o| o <= global) - 1;
        (a, global - self.offsets[a])
    }
}

/// One face's share of a view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceCoverage {
    /// Actor index.
    pub actor: usize,
    /// Face index within the actor.
    pub face: usize,
    /// Pixels at full resolution.
    pub pixels: f64,
    /// Pixels per square metre of face.
    pub ppa: f64,
}

/// The result of one query: pixels per face.
#[derive(Debug, Clone, PartialEq)]
pub struct CoverageImage {
    counts: Vec<u32>,
    pixel_weight: f64,
    layout: Arc<FaceLayout>,
}

impl CoverageImage {
    /// An image from per-face render-pixel counts (e.g. from another
    /// renderer); `pixel_weight` full-resolution pixels per count.
    pub fn from_counts(counts: Vec<u32>, pixel_weight: f64, layout: Arc<FaceLayout>) -> Result<CoverageImage> {
        if counts.len() != layout.areas.len() {
            return Err(Error::invalid(
                "counts",
                format!("{} faces", counts.len()),
                format!("the layout has {} faces", layout.areas.len()),
            ));
        }
        check::positive("pixel_weight", pixel_weight)?;
        Ok(CoverageImage { counts, pixel_weight, layout })
    }

    /// Render pixels per global face (before scaling to full resolution).
    pub fn raw_counts(&self) -> &[u32] {
        &self.counts
    }

    /// Full-resolution pixels per render pixel (1 / scale²).
    pub fn pixel_weight(&self) -> f64 {
        self.pixel_weight
    }

    /// The face indexing.
    pub fn layout(&self) -> &FaceLayout {
        &self.layout
    }

    /// Full-resolution pixels of global face `g`.
    pub fn pixels(&self, g: usize) -> f64 {
        self.counts[g] as f64 * self.pixel_weight
    }

    /// PPA (px/m²) of global face `g`.
    pub fn ppa(&self, g: usize) -> f64 {
        self.pixels(g) / self.layout.areas[g]
    }

    /// Full-resolution pixels of face `face` of actor `actor`.
    pub fn face_pixels(&self, actor: usize, face: usize) -> f64 {
        self.pixels(self.layout.offsets[actor] + face)
    }

    /// Full-resolution pixels over all faces of `actor`.
    pub fn actor_pixels(&self, actor: usize) -> f64 {
        let r = self.layout.offsets[actor]..self.layout.offsets[actor + 1];
        self.counts[r].iter().map(|&c| c as u64).sum::<u64>() as f64 * self.pixel_weight
    }

    /// Full-resolution pixels over all faces.
    pub fn total_pixels(&self) -> f64 {
        self.counts.iter().map(|&c| c as u64).sum::<u64>() as f64 * self.pixel_weight
    }

    /// Every face in global order (zeros included).
    pub fn faces(&self) -> impl Iterator<Item = FaceCoverage> + '_ {
        (0..self.counts.len()).map(|g| {
            let (actor, face) = self.layout.locate(g);
            FaceCoverage { actor, face, pixels: self.pixels(g), ppa: self.ppa(g) }
        })
    }
}

/// Bytes a renderer holds per render pixel: the reference renderer's depth
/// keys (8) and the owners it returns (4); the fast renderer holds less.
const RENDER_BYTES_PER_PIXEL: f64 = 12.0;

/// The render pixels of one frame of `camera` at render scale `scale`.
fn frame_pixels(camera: &Camera, scale: f64) -> f64 {
    let side = |n: u32| ((n as f64 * scale).round()).max(1.0);
    side(camera.width) * side(camera.height)
}

/// One query of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// The camera.
    pub camera: Camera,
    /// Where the drone is.
    pub pose: DronePose,
    /// Time step.
    pub t: usize,
}

/// A full-frame image of face ids, for people (see [`CoverageEngine::id_image`]).
#[derive(Debug, Clone, PartialEq)]
pub struct IdImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major owner per pixel: a global face index, [`OCCLUDER`] or [`BACKGROUND`].
    pub owners: Vec<u32>,
}

/// Answers pixel-density queries on one world. Immutable and `Sync`: share it
/// between threads.
#[derive(Debug)]
pub struct CoverageEngine {
    scene: Arc<scene::Scene>,
    /// Per step when an actor deforms (its faces' areas change), else one
    /// for every step.
    layouts: Vec<Arc<FaceLayout>>,
    options: CoverageOptions,
    scale: f64,
    horizon: usize,
    backend: Box<dyn CoverageBackend>,
}

const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<CoverageEngine>();
};

/// Refuses a render scale outside (0, 1] (field `render_scale`), as
/// [`CoverageEngine::new`] does: for settings checked before any engine is made.
pub fn check_render_scale(scale: f64) -> Result<()> {
    if scale.is_finite() && scale > 0.0 && scale <= 1.0 {
        Ok(())
    } else {
        Err(Error::invalid("render_scale", scale, "must be within (0, 1]"))
    }
}

impl CoverageEngine {
    /// Prepares `world` for queries. With [`Backend::Gpu`] this opens the GPU
    /// (once per process) and uploads the world's geometry; it fails with
    /// kind `Unsupported` when the build lacks the `gpu` feature or no
    /// adapter is found.
    pub fn new(world: &World, options: CoverageOptions) -> Result<CoverageEngine> {
        let scale = options.render_scale.unwrap_or(world.render_scale());
        check_render_scale(scale)?;
        Self::memory_estimate(world, &options).check("the coverage engine")?;
        check::positive("near", options.near)?;
        if !(options.far.is_finite() && options.far > options.near) {
            return Err(Error::invalid(
                "far",
                options.far,
                format!("must be finite and beyond near ({})", options.near),
            ));
        }
        let scene = Arc::new(scene::Scene::new(world));
        let backend = Self::backend_for(&scene, &options)?;
        let layouts = if world.actors().iter().any(|a| a.deforms()) {
            (0..world.time().horizon).map(|t| Arc::new(FaceLayout::at(world, t))).collect()
        } else {
            vec![Arc::new(FaceLayout::new(world))]
        };
        Ok(CoverageEngine { scene, layouts, options, scale, horizon: world.time().horizon, backend })
    }

    /// The memory an engine for `world` holds (the actors' triangles at
    /// every step, the cell grid, the set triangles and their tree), and the
    /// frames its workers render at once with the world's cameras, for the
    /// memory budget ([`crate::budget`]). [`CoverageEngine::new`] checks it.
    pub fn memory_estimate(world: &World, options: &CoverageOptions) -> Estimate {
        Self::memory_estimate_over(world, options, world.time().horizon)
    }

    /// [`CoverageEngine::memory_estimate`] for an engine over `horizon` steps
    /// of `world` (a replanner's windows).
    pub fn memory_estimate_over(world: &World, options: &CoverageOptions, horizon: usize) -> Estimate {
        let scale = options.render_scale.unwrap_or(world.render_scale());
        let mut e = Estimate::new();
        let tris: usize =
            world.actors().iter().map(|a| a.faces().iter().map(|f| f.triangles().len()).sum::<usize>()).sum();
        // A deforming actor's triangles are indexed too: their vertices
        // and three indices each.
        let indexed: f64 = world
            .actors()
            .iter()
            .filter_map(|a| match a.shape() {
                crate::world::ActorShape::Deforming(m) => {
                    Some(m.frames[0].len() as f64 * 24.0 + m.triangles.len() as f64 * 12.0)
                }
                _ => None,
            })
            .sum();
        e.add(
            "horizon",
            horizon,
            format!("for the actors' triangles at every step ({horizon} steps x {tris} triangles)"),
            horizon as f64
                * (tris as f64 * size_of::<scene::ActorTri>() as f64 + indexed + world.actors().len() as f64 * 64.0),
        );
        let m = world.map();
        let cells = m.nx() as f64 * m.ny() as f64;
        e.add(
            "height_map",
            format!("{} x {}", m.nx(), m.ny()),
            "for the cell grid",
            cells * size_of::<Option<scene::Cell>>() as f64
                + m.occluder_count() as f64 * size_of::<scene::Cell>() as f64,
        );
        let set = world.set().triangle_count() as f64;
        // A copy of each triangle, and the culling tree's leaves and inner
        // nodes (two boxes per triangle).
        e.add("set", format!("{set} triangles"), "for the set triangles and their tree", set * (72.0 + 2.0 * 64.0));
        let layouts = if world.actors().iter().any(|a| a.deforms()) { horizon as f64 } else { 1.0 };
        e.add("faces", world.face_count(), "for the face layouts", layouts * world.face_count() as f64 * 16.0);
        let frame = world.drones().iter().map(|d| frame_pixels(&d.camera, scale)).fold(0.0f64, f64::max);
        let workers = Self::workers(options) as f64;
        e.add(
            "render_scale",
            scale,
            format!("for the frames rendered at once ({workers} workers x {frame} pixels)"),
            workers * frame * RENDER_BYTES_PER_PIXEL,
        );
        e
    }

    /// How many frames a batch renders at once on the CPU.
    fn workers(options: &CoverageOptions) -> usize {
        match options.threads {
            Some(n) => n.max(1),
            None => rayon::current_num_threads(),
        }
    }

    /// Refuses a batch whose frames and results would exceed the memory
    /// budget, before anything is rendered.
    fn check_batch(&self, queries: &[Query]) -> Result<()> {
        let frame = queries.iter().map(|q| frame_pixels(&q.camera, self.scale)).fold(0.0f64, f64::max);
        let at_once = Self::workers(&self.options).min(queries.len().max(1)) as f64;
        let mut e = Estimate::new();
        e.add(
            "queries",
            queries.len(),
            format!("for the results ({} views x {} faces)", queries.len(), self.scene.face_count),
            // The counts of the whole batch, then each image's own copy.
            2.0 * queries.len() as f64 * self.scene.face_count as f64 * 4.0,
        );
        e.add(
            "camera",
            format!("{frame} render pixels"),
            format!("for the frames rendered at once ({at_once} x {frame} pixels)"),
            at_once * frame * RENDER_BYTES_PER_PIXEL,
        );
        e.check("the coverage query")
    }

    fn cpu(scene: &Arc<scene::Scene>, options: &CoverageOptions) -> Result<Box<dyn CoverageBackend>> {
        let threads = match options.threads {
            Some(n) if n > 1 => Threads::Pool(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::unsupported("threads", format!("cannot start {n} threads: {e}")))?,
            ),
            Some(_) => Threads::Caller,
            None => Threads::Global,
        };
        Ok(Box::new(CpuBackend::new(scene.clone(), options.renderer, threads)))
    }

    #[cfg(feature = "gpu")]
    fn backend_for(scene: &Arc<scene::Scene>, options: &CoverageOptions) -> Result<Box<dyn CoverageBackend>> {
        let gpu_renderer = || {
            if options.renderer == Renderer::Reference {
                return Err(Error::invalid("renderer", "reference", "the reference renderer runs on the CPU only"));
            }
            Ok(())
        };
        match options.backend {
            Backend::Cpu => Self::cpu(scene, options),
            Backend::Gpu => {
                gpu_renderer()?;
                Ok(Box::new(gpu::GpuBackend::new(scene, gpu::Context::shared()?, options.gpu_path)?))
            }
            Backend::Auto => match gpu::Context::shared() {
                Ok(ctx) if !ctx.is_software() && options.renderer == Renderer::Fast => {
                    Ok(Box::new(gpu::GpuBackend::new(scene, ctx, options.gpu_path)?))
                }
                _ => Self::cpu(scene, options),
            },
        }
    }

    #[cfg(not(feature = "gpu"))]
    fn backend_for(scene: &Arc<scene::Scene>, options: &CoverageOptions) -> Result<Box<dyn CoverageBackend>> {
        match options.backend {
            Backend::Gpu => Err(Error::unsupported(
                "backend",
                "gpu: this build of vp4d has no GPU backend (build with the cargo feature `gpu`)",
            )),
            Backend::Cpu | Backend::Auto => Self::cpu(scene, options),
        }
    }

    /// The render scale in use.
    pub fn render_scale(&self) -> f64 {
        self.scale
    }

    /// The options it was built with.
    pub fn options(&self) -> CoverageOptions {
        self.options
    }

    /// What renders its queries (the choice `Backend::Auto` made).
    pub fn backend(&self) -> BackendInfo {
        self.backend.info()
    }

    /// The face indexing of its images (the areas at step 0).
    pub fn layout(&self) -> &FaceLayout {
        &self.layouts[0]
    }

    /// The face indexing of its images of step `t`, with that step's areas.
    pub fn layout_at(&self, t: usize) -> &Arc<FaceLayout> {
        &self.layouts[t.min(self.layouts.len() - 1)]
    }

    /// The view a query renders.
    pub fn view(&self, camera: &Camera, pose: &DronePose) -> View {
        View::new(camera, pose, self.scale, self.options.near, self.options.far)
    }

    fn check(&self, camera: &Camera, pose: &DronePose, t: usize) -> Result<()> {
        if t >= self.horizon {
            return Err(Error::invalid("t", t, format!("beyond the horizon (steps 0..{})", self.horizon)));
        }
        for (c, v) in [pose.x, pose.y, pose.z, pose.yaw].into_iter().enumerate() {
            check::finite(&format!("pose[{c}]"), v)?;
        }
        camera.validate().map_err(|e| e.at("camera"))
    }

    /// Pixels per face seen by `camera` at `pose` at step `t`.
    pub fn query(&self, camera: &Camera, pose: &DronePose, t: usize) -> Result<CoverageImage> {
        self.check(camera, pose, t)?;
        Ok(self.render(&[Query { camera: *camera, pose: *pose, t }])?.remove(0))
    }

    /// Many queries at once (in parallel on the CPU, in one submission per
    /// batch on the GPU); results in query order, identical whatever the
    /// thread count or batch size. Validates every query before rendering any.
    pub fn query_many(&self, queries: &[Query]) -> Result<Vec<CoverageImage>> {
        for (k, q) in queries.iter().enumerate() {
            self.check(&q.camera, &q.pose, q.t).map_err(|e| e.at(&format!("queries[{k}]")))?;
        }
        self.render(queries)
    }

    fn render(&self, queries: &[Query]) -> Result<Vec<CoverageImage>> {
        self.check_batch(queries)?;
        let views: Vec<ViewAt> =
            queries.iter().map(|q| ViewAt { view: self.view(&q.camera, &q.pose), t: q.t }).collect();
        let faces = self.scene.face_count;
        let mut counts = vec![0u32; faces * views.len()];
        self.backend.count(&views, &mut counts)?;
        Ok(views
            .iter()
            .enumerate()
            .map(|(k, v)| CoverageImage {
                counts: counts[k * faces..(k + 1) * faces].to_vec(),
                pixel_weight: v.view.pixel_weight,
                layout: self.layout_at(v.t).clone(),
            })
            .collect())
    }

    /// The full frame as face ids, for pictures: always the CPU reference
    /// renderer, whatever the backend.
    pub fn id_image(&self, camera: &Camera, pose: &DronePose, t: usize) -> Result<IdImage> {
        self.check(camera, pose, t)?;
        let frame = frame_pixels(camera, self.scale);
        let pixels = format!("{frame} render pixels");
        crate::budget::check_one("the id image", "camera", pixels, "for the frame", frame * RENDER_BYTES_PER_PIXEL)?;
        let view = self.view(camera, pose);
        Ok(IdImage { width: view.width, height: view.height, owners: render::reference(&self.scene, &view, t) })
    }
}

/// One query on a world with default options (see [`CoverageEngine`] to
/// answer many).
pub fn coverage(world: &World, camera: &Camera, pose: &DronePose, t: usize) -> Result<CoverageImage> {
    CoverageEngine::new(world, CoverageOptions::default())?.query(camera, pose, t)
}
