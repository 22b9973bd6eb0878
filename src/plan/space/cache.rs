//! A cache of rendered views keyed by (camera, lattice state), so that a
//! planner never renders the same view twice. Two drones share an entry only
//! when their cameras (intrinsics, tilt) and altitudes are identical: the
//! reference code keys by state alone and so scores a drone with another
//! drone's camera; this cache does not.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use crate::coverage::{CoverageEngine, CoverageImage, Query};
use crate::error::Result;
use crate::plan::space::lattice::{State, camera_key, state_position};
use crate::world::{DronePose, World};

type Key = ([u64; 7], State);

/// What a [`ViewCache`] holds, without its world and engine: the rendered
/// views and the per-camera memo. A planner that works in slices (the
/// online replanner plans one drone per call) keeps them between the
/// caches it makes on the same world, and carries still-valid views over
/// to the next world ([`CacheParts::carry`]).
#[derive(Debug, Default)]
pub(crate) struct CacheParts {
    views: HashMap<Key, Arc<CoverageImage>>,
    memo: Memo,
}

impl CacheParts {
    /// The views of steps `shift ..` moved to steps `0 ..` (the next world
    /// starts `shift` steps later) where `keep(step)` says the views of that
    /// (old) step are still valid; the memo is dropped (it is derived from
    /// the whole world). Returns the parts and how many views were kept.
    pub(crate) fn carry(self, shift: u32, keep: impl Fn(u32) -> bool) -> (CacheParts, usize) {
        let views: HashMap<Key, Arc<CoverageImage>> = self
            .views
            .into_iter()
            .filter(|((_, s), _)| s.t >= shift && keep(s.t))
            .map(|((cam, s), img)| ((cam, State { t: s.t - shift, ..s }), img))
            .collect();
        let kept = views.len();
        (CacheParts { views, memo: Memo::default() }, kept)
    }

    /// The same views (shared images), without the memo.
    pub(crate) fn clone_views(&self) -> CacheParts {
        CacheParts { views: self.views.clone(), memo: Memo::default() }
    }
}

/// Rendered views of one world's lattice states. `Sync`: planners may fill
/// it from several threads; results do not depend on the order.
#[derive(Debug)]
pub struct ViewCache<'a> {
    world: &'a World,
    engine: &'a CoverageEngine,
    views: Mutex<HashMap<Key, Arc<CoverageImage>>>,
    hits: AtomicU64,
    misses: AtomicU64,
    shared: bool,
    memo: Memo,
}

/// Values derived once per camera, by type (see [`ViewCache::memo`]).
#[derive(Default)]
struct Memo(Mutex<HashMap<(TypeId, [u64; 7]), MemoValue>>);

type MemoValue = Arc<dyn Any + Send + Sync>;

impl std::fmt::Debug for Memo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Memo({} values)", self.0.lock().map_or(0, |m| m.len()))
    }
}

impl<'a> ViewCache<'a> {
    /// An empty cache rendering with `engine` (built on `world`).
    pub fn new(world: &'a World, engine: &'a CoverageEngine) -> ViewCache<'a> {
        ViewCache {
            world,
            engine,
            views: Mutex::new(HashMap::new()),
            hits: AtomicU64::new(0),
            misses: AtomicU64::new(0),
            shared: false,
            memo: Memo::default(),
        }
    }

    /// A cache on `world` that starts from `parts` (views and memo made on
    /// this same world, or carried over to it by [`CacheParts::carry`]).
    pub(crate) fn from_parts(world: &'a World, engine: &'a CoverageEngine, parts: CacheParts) -> ViewCache<'a> {
        ViewCache { views: Mutex::new(parts.views), memo: parts.memo, ..ViewCache::new(world, engine) }
    }

    /// What the cache holds, to start a later cache from.
    pub(crate) fn into_parts(self) -> CacheParts {
        CacheParts { views: self.views.into_inner().expect("no panics while locked"), memo: self.memo }
    }

    /// A cache that, like the GreedyPerspectives code, keys views by lattice
    /// state only: a drone then plans with whatever camera first rendered
    /// the state. Only for measuring that behaviour's effect.
    pub fn shared_like_reference(world: &'a World, engine: &'a CoverageEngine) -> ViewCache<'a> {
        ViewCache { shared: true, ..ViewCache::new(world, engine) }
    }

    /// Views are keyed without the velocity: it changes nothing the camera sees.
    fn key(&self, drone: usize, s: State) -> Key {
        if self.shared {
            return ([0; 7], s.view());
        }
        let d = &self.world.drones()[drone];
        (camera_key(&d.camera, d.start.z), s.view())
    }

    fn query(&self, drone: usize, s: State) -> Query {
        let p = state_position(self.world, drone, s);
        let pose = DronePose::new(p.x, p.y, p.z, self.world.lattice().yaw_of(s.k as u32));
        Query { camera: self.world.drones()[drone].camera, pose, t: s.t as usize }
    }

    /// The view of `drone` at lattice state `s`, rendered on first use.
    pub fn get(&self, drone: usize, s: State) -> Result<Arc<CoverageImage>> {
        let key = self.key(drone, s);
        if let Some(img) = self.views.lock().expect("no panics while locked").get(&key) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(img.clone());
        }
        self.misses.fetch_add(1, Ordering::Relaxed);
        let q = self.query(drone, s);
        let img = Arc::new(self.engine.query(&q.camera, &q.pose, q.t)?);
        Ok(self.views.lock().expect("no panics while locked").entry(key).or_insert(img).clone())
    }

    /// Renders, in one parallel batch, every view of `states` (of `drone`)
    /// not yet cached.
    pub fn prefetch(&self, drone: usize, states: &[State]) -> Result<()> {
        let missing: Vec<State> = {
            let views = self.views.lock().expect("no panics while locked");
            // By view: states at other velocities share one.
            let mut m: Vec<State> =
                states.iter().map(|s| s.view()).filter(|&s| !views.contains_key(&self.key(drone, s))).collect();
            m.sort();
            m.dedup();
            m
        };
        let queries: Vec<Query> = missing.iter().map(|&s| self.query(drone, s)).collect();
        let images = self.engine.query_many(&queries)?;
        self.misses.fetch_add(images.len() as u64, Ordering::Relaxed);
        let mut views = self.views.lock().expect("no panics while locked");
        for (s, img) in missing.into_iter().zip(images) {
            views.entry(self.key(drone, s)).or_insert_with(|| Arc::new(img));
        }
        Ok(())
    }

    /// A value derived from this world for the camera of `drone`
    /// (intrinsics, tilt, altitude), built by `make` the first time a `T`
    /// is asked for that camera and kept as long as the cache: what a
    /// planner knows of a camera's views without rendering them (the view
    /// search's estimated views), shared by every drone with that camera.
    pub(crate) fn memo<T: Any + Send + Sync>(&self, drone: usize, make: impl FnOnce() -> T) -> Arc<T> {
        let d = &self.world.drones()[drone];
        let key = (TypeId::of::<T>(), camera_key(&d.camera, d.start.z));
        let value =
            self.memo.0.lock().expect("no panics while locked").entry(key).or_insert_with(|| Arc::new(make())).clone();
        value.downcast::<T>().expect("memo values are keyed by their type")
    }

    /// Number of distinct views held.
    pub fn len(&self) -> usize {
        self.views.lock().expect("no panics while locked").len()
    }

    /// Whether nothing is cached yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(hits, renders)` so far.
    pub fn stats(&self) -> (u64, u64) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }
}
