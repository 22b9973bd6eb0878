//! Tables that planners derive from a world's fixed parts (its map, set,
//! drones' limits and lattice) and that a live shoot would otherwise build
//! again on every tick's window: built once per key and shared by a world
//! and every clone of it (its windows), dropped with the last of them.

use std::any::Any;
use std::sync::{Arc, Mutex};

/// Most tables kept per world family (a few per drone); past it the oldest
/// goes.
const KEPT: usize = 64;

type Entry = Box<dyn Any + Send + Sync>;

/// The shared tables of a world and its clones. Equal and printed as
/// nothing: it is a cache, not part of what the world is.
#[derive(Clone, Default)]
pub(crate) struct Derived(Arc<Mutex<Vec<Entry>>>);

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Derived")
    }
}

impl PartialEq for Derived {
    fn eq(&self, _: &Derived) -> bool {
        true
    }
}

impl Derived {
    /// The table of `key`, made by `make` the first time (outside the lock:
    /// two threads may both make it, and one is kept). Keys of different
    /// types never meet.
    pub(crate) fn get<K, V>(&self, key: K, make: impl FnOnce() -> V) -> Arc<V>
    where
        K: PartialEq + Send + Sync + 'static,
        V: Send + Sync + 'static,
    {
        let find = |entries: &[Entry]| {
            entries
                .iter()
                .find_map(|e| e.downcast_ref::<(K, Arc<V>)>().filter(|(k, _)| *k == key).map(|(_, v)| v.clone()))
        };
        // A poisoned lock (a panic elsewhere while it was held) still holds
        // finished tables.
        if let Some(v) = find(&self.0.lock().unwrap_or_else(|e| e.into_inner())) {
            return v;
        }
        let v = Arc::new(make());
        let mut entries = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(kept) = find(&entries) {
            return kept;
        }
        if entries.len() >= KEPT {
            entries.remove(0);
        }
        entries.push(Box::new((key, v.clone())));
        v
    }
}
