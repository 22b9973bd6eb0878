//! What renders a batch of views: the CPU renderers or the GPU (feature
//! `gpu`), behind one trait so that the engine, the planners and the C ABI
//! do not care which.

use std::fmt;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use super::camera::View;
use super::options::{Backend, Renderer, Threads};
use super::render;
use super::scene::Scene;
use crate::error::Result;

/// What a [`super::CoverageEngine`] renders with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BackendInfo {
    /// [`Backend::Cpu`] or [`Backend::Gpu`] (never `Auto`: the choice made).
    pub backend: Backend,
    /// The GPU adapter's name (`None` on the CPU).
    pub adapter: Option<String>,
    /// Adapter type as wgpu reports it: `DiscreteGpu`, `IntegratedGpu`,
    /// `Cpu` (a software rasteriser), ...
    pub device_type: Option<String>,
    /// Graphics API: `Vulkan`, `Metal`, `Dx12`, `Gl`.
    pub api: Option<String>,
}

impl fmt::Display for BackendInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.adapter, &self.device_type, &self.api) {
            (Some(a), Some(t), Some(api)) => write!(f, "gpu: {a} ({t}, {api})"),
            _ => write!(f, "cpu"),
        }
    }
}

/// One view of a batch, at its time step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ViewAt {
    pub view: View,
    pub t: usize,
}

/// Counts render pixels per face for batches of views. Implementations are
/// shared between threads and must give counts that do not depend on the
/// batch's size, order or thread count.
pub(crate) trait CoverageBackend: Send + Sync + fmt::Debug {
    /// What renders.
    fn info(&self) -> BackendInfo;

    /// Writes view `k`'s counts to `counts[k * faces..(k + 1) * faces]`,
    /// `faces` being the scene's face count. Views are already validated.
    fn count(&self, views: &[ViewAt], counts: &mut [u32]) -> Result<()>;
}

/// The CPU renderers on rayon.
#[derive(Debug)]
pub(crate) struct CpuBackend {
    scene: Arc<Scene>,
    renderer: Renderer,
    threads: Threads,
    /// Render buffers of finished batches, for the next ones: a planner
    /// asks for a few views at a time, and a fresh full-resolution buffer
    /// per batch cost more in page faults and zeroing than the rendering
    /// itself. Freed with the engine.
    scratch: Mutex<Vec<render::Scratch>>,
}

/// A render buffer lent from the backend's pool, returned when dropped.
struct Lent<'a> {
    scratch: Option<render::Scratch>,
    pool: &'a Mutex<Vec<render::Scratch>>,
}

impl Drop for Lent<'_> {
    fn drop(&mut self) {
        // A poisoned pool only loses the buffer (never a panic in a destructor).
        if let (Some(s), Ok(mut pool)) = (self.scratch.take(), self.pool.lock()) {
            pool.push(s);
        }
    }
}

impl CpuBackend {
    pub fn new(scene: Arc<Scene>, renderer: Renderer, threads: Threads) -> CpuBackend {
        CpuBackend { scene, renderer, threads, scratch: Mutex::new(Vec::new()) }
    }

    fn lend(&self) -> Lent<'_> {
        let s = self.scratch.lock().ok().and_then(|mut p| p.pop()).unwrap_or_default();
        Lent { scratch: Some(s), pool: &self.scratch }
    }

    fn render(&self, v: &ViewAt, scratch: &mut render::Scratch, counts: &mut [u32]) {
        match self.renderer {
            Renderer::Fast => render::fast(&self.scene, &v.view, v.t, scratch, counts),
            Renderer::Reference => {
                counts.fill(0);
                render::count_owners(&render::reference(&self.scene, &v.view, v.t), counts)
            }
        }
    }
}

impl CoverageBackend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo { backend: Backend::Cpu, adapter: None, device_type: None, api: None }
    }

    fn count(&self, views: &[ViewAt], counts: &mut [u32]) -> Result<()> {
        let faces = self.scene.face_count;
        if faces == 0 {
            return Ok(());
        }
        let par = |counts: &mut [u32]| {
            counts
                .par_chunks_mut(faces)
                .zip(views.par_iter())
                .for_each_init(|| self.lend(), |s, (c, v)| self.render(v, s.scratch.as_mut().expect("lent"), c))
        };
        match &self.threads {
            Threads::Pool(pool) => pool.install(|| par(counts)),
            Threads::Global => par(counts),
            Threads::Caller => {
                let mut s = self.lend();
                for (c, v) in counts.chunks_mut(faces).zip(views) {
                    self.render(v, s.scratch.as_mut().expect("lent"), c);
                }
            }
        }
        Ok(())
    }
}
