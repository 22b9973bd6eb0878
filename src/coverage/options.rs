//! What an engine is asked to render with: the CPU renderer, the
//! hardware, the GPU path, the threads, the render scale and the clipping
//! planes. Apart from the engine so that the backends can read them
//! without depending on the engine that owns them.

use super::camera::{DEFAULT_FAR, DEFAULT_NEAR};
use crate::error::{Error, Result};

/// Which hardware answers queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// A hardware GPU when this build has the `gpu` feature and one is found,
    /// otherwise the CPU. Software adapters (lavapipe, WARP) are never picked
    /// automatically: they are slower than the CPU renderer.
    #[default]
    Auto,
    /// The CPU renderers.
    Cpu,
    /// The GPU (any adapter, software ones included); `Unsupported` when the
    /// build lacks the `gpu` feature or no adapter is found.
    Gpu,
}

impl Backend {
    /// Parses `auto`, `cpu` or `gpu`.
    pub fn parse(field: &str, s: &str) -> Result<Backend> {
        match s {
            "auto" => Ok(Backend::Auto),
            "cpu" => Ok(Backend::Cpu),
            "gpu" => Ok(Backend::Gpu),
            other => Err(Error::invalid(field, other, "expected auto, cpu or gpu")),
        }
    }
}

/// Which renderer answers queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Renderer {
    /// Footprint-restricted rendering (default).
    #[default]
    Fast,
    /// Full-frame z-buffer over everything (the oracle; slower).
    Reference,
}

/// How the GPU backend renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GpuPath {
    /// Compute only (default): one invocation per pixel of the actors'
    /// footprints, testing actor triangles, marching the height map and
    /// walking a hierarchy of the set-mesh triangles (two-sided). Same
    /// counts as the CPU renderer but for rare f32 rounding at edges; no
    /// raster hardware needed (data-centre GPUs have little).
    #[default]
    Compute,
    /// The raster pipeline: every box, set and actor triangle drawn into face-id
    /// tiles, then histogrammed. Counts within a few pixels per face of the
    /// CPU's (the hardware's sub-pixel snapping).
    Raster,
}

/// Options of a [`CoverageEngine`](super::CoverageEngine).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageOptions {
    /// Render scale in (0, 1]; `None` takes the world's default (0.1 on
    /// GreedyPerspectives worlds, as the reference renders 400 x 300).
    pub render_scale: Option<f64>,
    /// Near plane, metres.
    pub near: f64,
    /// Far plane, metres.
    pub far: f64,
    /// CPU renderer (the GPU has one).
    pub renderer: Renderer,
    /// CPU or GPU.
    pub backend: Backend,
    /// The GPU backend's path.
    pub gpu_path: GpuPath,
    /// Worker threads for batches: `None` uses rayon's global pool, `Some(0)`
    /// or `Some(1)` only the caller's thread, `Some(n)` a pool of `n` threads.
    pub threads: Option<usize>,
}

impl Default for CoverageOptions {
    fn default() -> Self {
        CoverageOptions {
            render_scale: None,
            near: DEFAULT_NEAR,
            far: DEFAULT_FAR,
            renderer: Renderer::Fast,
            backend: Backend::Auto,
            gpu_path: GpuPath::Compute,
            threads: None,
        }
    }
}

/// Where the CPU renderer runs a batch.
#[derive(Debug)]
pub(crate) enum Threads {
    /// rayon's global pool.
    Global,
    /// Only the caller's thread.
    Caller,
    /// A pool of the engine's own.
    Pool(rayon::ThreadPool),
}
