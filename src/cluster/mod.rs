//! Chapter 2 of the thesis: grouping the images of a large outdoor capture
//! that look at the same structures, in groups of a fixed size (or a fixed
//! number of clusters), from a COLMAP reconstruction ([`colmap`]) or a CSV
//! of poses.
//!
//! Four methods ([`Method`]), as the thesis compares them:
//! - `sequence`: consecutive images in capture order;
//! - `grid`: a grid on the ground plane, each cell's group the images
//!   nearest its centre;
//! - `ray-ground`: where the ray through each image's centre pixel meets the
//!   ground plane, clustered by K-medoids;
//! - `shared-points`: the number of SfM tie points two images share, as a
//!   distance for K-medoids, and groups of the images that share the most
//!   points with each medoid (the thesis's best).
//!
//! Every grouping comes with its quality measures ([`Quality`]), so that
//! methods can be compared on a capture.

pub mod colmap;
pub mod ground;
pub mod kmedoids;
pub mod model;

use glam::DVec2;

use crate::error::{Error, Result};
pub use ground::Plane;
pub use model::{CameraModel, Image, Model, ModelSource, Point3D};

/// A clustering method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Consecutive images in capture order.
    Sequence,
    /// Cells of a grid on the ground plane.
    Grid,
    /// K-medoids on where the images' centre rays meet the ground.
    RayGround,
    /// K-medoids on shared tie points.
    SharedPoints,
}

impl Method {
    /// The CLI and JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sequence => "sequence",
            Method::Grid => "grid",
            Method::RayGround => "ray-ground",
            Method::SharedPoints => "shared-points",
        }
    }

    /// The method of a CLI name.
    pub fn from_name(name: &str) -> Option<Method> {
        [Method::Sequence, Method::Grid, Method::RayGround, Method::SharedPoints].into_iter().find(|m| m.name() == name)
    }
}

/// What the user asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Groups of exactly N images (groups may overlap; see each method).
    Size(usize),
    /// K clusters that partition the images.
    Clusters(usize),
}

/// Settings of [`cluster`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterSettings {
    /// The method.
    pub method: Method,
    /// Group size or cluster count.
    pub target: Target,
    /// Seed of the K-medoids initialisation and the ground-plane fit.
    pub seed: u64,
    /// The ground plane; `None`: fitted to the tie points.
    pub ground: Option<Plane>,
}

/// Most images the dense shared-point matrix is made for
/// (`n^2` 4-byte counts: 400 MB at the cap), refused beyond it before
/// anything is allocated.
pub const MAX_IMAGES: usize = 10_000;

/// A grouping and how good it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Grouping {
    /// The method that made it.
    pub method: Method,
    /// The groups, as indices into `model.images`.
    pub groups: Vec<Vec<usize>>,
    /// The medoid of each group (K-medoid methods), as indices into `model.images`.
    pub medoids: Option<Vec<usize>>,
    /// The ground plane used (grid, ray-ground, and the footprints).
    pub ground: Option<Plane>,
    /// The quality measures.
    pub quality: Quality,
}

/// The quality measures of a grouping (thesis 2.4), each averaged over the
/// groups of two or more images (0 when there are none).
#[derive(Debug, Clone, PartialEq)]
pub struct Quality {
    /// Mean number of tie points two images of a group share (`None`
    /// without tie points).
    pub mean_shared_points: Option<f64>,
    /// Mean angle between the viewing directions of two images of a group, degrees.
    pub mean_view_angle_deg: f64,
    /// Mean intersection over union of the ground footprints of two images
    /// of a group (`None` without a ground plane).
    pub mean_footprint_overlap: Option<f64>,
    /// The size of each group.
    pub group_sizes: Vec<usize>,
    /// Images in no group.
    pub images_in_no_group: usize,
    /// Images in more than one group.
    pub images_in_several_groups: usize,
}

/// Groups the images of `model` (see the module docs and each [`Method`]).
pub fn cluster(model: &Model, settings: &ClusterSettings) -> Result<Grouping> {
    let n = model.images.len();
    if n == 0 {
        return Err(Error::invalid("images", 0, "the model has no images to group"));
    }
    if n > MAX_IMAGES {
        return Err(Error::invalid("images", n, format!("more than {MAX_IMAGES} images")));
    }
    // The pairwise tables (shared-point counts, dissimilarities) grow with
    // the square of the images.
    let what = format!("for the pairwise tables ({n} x {n})");
    crate::budget::check_one("clustering", "images", n, &what, n as f64 * n as f64 * 12.0)?;
    match settings.target {
        Target::Size(s) if s == 0 || s > n => {
            return Err(Error::invalid("size", s, format!("must be within 1..={n} (the model's images)")));
        }
        Target::Clusters(k) if k == 0 || k > n => {
            return Err(Error::invalid("clusters", k, format!("must be within 1..={n} (the model's images)")));
        }
        _ => {}
    }
    // A given or fitted ground; the footprints and ray-ground need one.
    let ground = match settings.ground {
        Some(g) => Some(g.validated()?),
        None => ground::fit(model, settings.seed),
    };
    let shared = if model.points.is_empty() { None } else { Some(shared_counts(model)) };
    let (groups, medoids) = match settings.method {
        Method::Sequence => (sequence(n, settings.target), None),
        Method::Grid => {
            // The grid needs only the ground's orientation.
            let Some(g) = ground.or_else(|| ground::orientation_plane(model)) else {
                return Err(Error::invalid(
                    "ground",
                    "none",
                    "grid needs a ground plane: no tie points to fit one to and no common viewing direction; give one (--ground)",
                ));
            };
            (grid(&g.project_all(&centres(model)), settings.target), None)
        }
        Method::RayGround => {
            let Some(g) = ground.as_ref() else {
                return Err(Error::invalid(
                    "ground",
                    "none",
                    "ray-ground needs a ground plane: fewer than 3 tie points, or no plane through them with the cameras on one side; give one (--ground a,b,c,d)",
                ));
            };
            let hits = ground::centre_ray_hits(model, g);
            if let Some(i) = hits.iter().position(|h| !h.is_finite()) {
                return Err(Error::invalid(
                    format!("images[{i}]"),
                    model.images[i].id,
                    "its centre ray meets the ground at a non-finite point (a pose or intrinsics out of range)",
                ));
            }
            let dist = |a: usize, b: usize| hits[a].distance(hits[b]);
            // The medoid first, whatever else shares its point.
            let closeness = |m: usize, j: usize| if m == j { f64::INFINITY } else { -dist(m, j) };
            let (groups, medoids) = medoid_groups(n, settings.target, settings.seed, &dist, &closeness)?;
            (groups, Some(medoids))
        }
        Method::SharedPoints => {
            let Some(s) = shared.as_ref() else {
                return Err(Error::invalid(
                    "points3D",
                    "none",
                    "shared-points needs SfM tie points with their tracks (points3D.txt or points3D.bin)",
                ));
            };
            let dist = |a: usize, b: usize| s.distance(a, b);
            let closeness =
                |m: usize, j: usize| if m == j { f64::INFINITY } else { s.get(m, j) as f64 - s.distance(m, j) * 1e-9 };
            let (groups, medoids) = medoid_groups(n, settings.target, settings.seed, &dist, &closeness)?;
            (groups, Some(medoids))
        }
    };
    let quality = quality(model, &groups, shared.as_ref(), ground.as_ref());
    Ok(Grouping { method: settings.method, groups, medoids, ground, quality })
}

/// `sequence`: for a size N, consecutive runs of N in capture order; the
/// last group is the last N images, so that every group has N (it overlaps
/// the one before it when N does not divide the count). For K clusters,
/// K consecutive runs whose sizes differ by at most one.
fn sequence(n: usize, target: Target) -> Vec<Vec<usize>> {
    match target {
        Target::Size(s) => {
            let mut out: Vec<Vec<usize>> = (0..n / s).map(|g| (g * s..(g + 1) * s).collect()).collect();
            if !n.is_multiple_of(s) {
                out.push((n - s..n).collect());
            }
            out
        }
        Target::Clusters(k) => {
            (0..k).map(|g| (g * n / k..(g + 1) * n / k).collect()).filter(|v: &Vec<usize>| !v.is_empty()).collect()
        }
    }
}

/// `grid`: square cells over the cameras' positions on the ground plane.
/// For a size N the cell side makes about n / N cells over the cameras'
/// bounding box; every cell holding at least ceil(N / 2) cameras gives the
/// group of the N cameras nearest its centre (so groups of neighbouring
/// cells can overlap; cells with fewer are skipped, unless every cell has
/// fewer: then the fullest cells count). For K clusters the
/// side makes about K cells, and each camera belongs to its cell's cluster
/// (empty cells give none, so the count can differ from K).
fn grid(points: &[DVec2], target: Target) -> Vec<Vec<usize>> {
    let n = points.len();
    let (lo, hi) = points
        .iter()
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let cells_wanted = match target {
        Target::Size(s) => (n as f64 / s as f64).max(1.0),
        Target::Clusters(k) => k as f64,
    };
    let extent = (hi - lo).max(DVec2::splat(1e-9));
    let side = (extent.x * extent.y / cells_wanted).sqrt().max(extent.max_element() / cells_wanted).max(1e-9);
    let (nx, ny) = (((extent.x / side).ceil() as usize).max(1), ((extent.y / side).ceil() as usize).max(1));
    let cell_of = |p: DVec2| {
        let c = ((p - lo) / side).floor();
        ((c.x as usize).min(nx - 1), (c.y as usize).min(ny - 1))
    };
    // Only the cells that hold cameras (a long, thin capture would make a
    // dense grid of up to n^2 cells), in a fixed order.
    let mut members: std::collections::BTreeMap<(usize, usize), Vec<usize>> = std::collections::BTreeMap::new();
    for (i, p) in points.iter().enumerate() {
        members.entry(cell_of(*p)).or_default().push(i);
    }
    match target {
        Target::Clusters(_) => members.into_values().collect(),
        Target::Size(s) => {
            // Cells with at least half a group; if none has (cameras spread
            // evenly), the fullest cells.
            let fullest = members.values().map(Vec::len).max().unwrap_or(0);
            let need = s.div_ceil(2).min(fullest);
            let mut out = Vec::new();
            for (&(cx, cy), m) in &members {
                if m.len() < need {
                    continue;
                }
                let centre = lo + (DVec2::new(cx as f64, cy as f64) + 0.5) * side;
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| {
                    points[a].distance(centre).total_cmp(&points[b].distance(centre)).then(a.cmp(&b))
                });
                order.truncate(s);
                order.sort_unstable();
                out.push(order);
            }
            out
        }
    }
}

/// K-medoids on `dist`, then for a size N (K = ceil(n / N) medoids) the N
/// images `closeness` ranks first for each medoid (the medoid itself
/// included), or for K clusters each image with its nearest medoid.
#[allow(clippy::type_complexity)]
fn medoid_groups(
    n: usize,
    target: Target,
    seed: u64,
    dist: &dyn Fn(usize, usize) -> f64,
    closeness: &dyn Fn(usize, usize) -> f64,
) -> Result<(Vec<Vec<usize>>, Vec<usize>)> {
    let k = match target {
        Target::Size(s) => n.div_ceil(s),
        Target::Clusters(k) => k,
    };
    let km = kmedoids::k_medoids(n, k, dist, seed)?;
    let groups = match target {
        Target::Clusters(_) => {
            let mut g = vec![Vec::new(); k];
            for (i, &m) in km.assignment.iter().enumerate() {
                g[m].push(i);
            }
            g
        }
        Target::Size(s) => km
            .medoids
            .iter()
            .map(|&m| {
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| closeness(m, b).total_cmp(&closeness(m, a)).then(a.cmp(&b)));
                order.truncate(s);
                order.sort_unstable();
                order
            })
            .collect(),
    };
    Ok((groups, km.medoids))
}

/// The camera centres of the model's images.
fn centres(model: &Model) -> Vec<glam::DVec3> {
    model.images.iter().map(Image::center).collect()
}

/// Tie points shared between every two images (a dense symmetric matrix),
/// and each image's own count.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedCounts {
    n: usize,
    counts: Vec<u32>,
    own: Vec<u32>,
}

impl SharedCounts {
    /// Points images `a` and `b` (indices into `images`) both observe.
    pub fn get(&self, a: usize, b: usize) -> u32 {
        self.counts[a * self.n + b]
    }

    /// Points image `a` observes.
    pub fn own(&self, a: usize) -> u32 {
        self.own[a]
    }

    /// The distance the clustering uses: `1 - s_ab / sqrt(n_a n_b)` (the
    /// cosine distance of the two images' point sets: 0 for the same set, 1
    /// for none shared), 0 from an image to itself.
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        if a == b {
            return 0.0;
        }
        let norm = (self.own[a] as f64 * self.own[b] as f64).sqrt();
        if norm == 0.0 { 1.0 } else { 1.0 - self.get(a, b) as f64 / norm }
    }
}

/// Counts the tie points every two images share, from the tracks.
pub fn shared_counts(model: &Model) -> SharedCounts {
    let n = model.images.len();
    let index = model.image_index();
    let at = |id: u32| index.binary_search_by_key(&id, |&(i, _)| i).ok().map(|k| index[k].1);
    let mut counts = vec![0u32; n * n];
    let mut own = vec![0u32; n];
    let mut track: Vec<usize> = Vec::new();
    for p in &model.points {
        track.clear();
        track.extend(p.track.iter().filter_map(|&id| at(id)));
        // A hand-built model may repeat an image in a track: once each.
        track.sort_unstable();
        track.dedup();
        for (x, &a) in track.iter().enumerate() {
            own[a] += 1;
            for &b in &track[x + 1..] {
                counts[a * n + b] += 1;
                counts[b * n + a] += 1;
            }
        }
    }
    SharedCounts { n, counts, own }
}

/// The measures of `groups` (see [`Quality`]).
fn quality(model: &Model, groups: &[Vec<usize>], shared: Option<&SharedCounts>, ground: Option<&Plane>) -> Quality {
    let dirs: Vec<glam::DVec3> = model.images.iter().map(Image::view_direction).collect();
    let footprints = ground.map(|g| ground::footprints(model, g));
    let per_group = |f: &dyn Fn(usize, usize) -> f64| -> f64 {
        let (mut sum, mut count) = (0.0, 0usize);
        for g in groups.iter().filter(|g| g.len() >= 2) {
            let (mut s, mut c) = (0.0, 0usize);
            for (x, &a) in g.iter().enumerate() {
                for &b in &g[x + 1..] {
                    s += f(a, b);
                    c += 1;
                }
            }
            sum += s / c as f64;
            count += 1;
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    };
    let mean_view_angle_deg = per_group(&|a, b| dirs[a].dot(dirs[b]).clamp(-1.0, 1.0).acos().to_degrees());
    let mean_shared_points = shared.map(|s| per_group(&|a, b| s.get(a, b) as f64));
    let mean_footprint_overlap = footprints.as_ref().map(|f| per_group(&|a, b| ground::iou(&f[a], &f[b])));
    let mut seen = vec![0usize; model.images.len()];
    for g in groups {
        for &i in g {
            seen[i] += 1;
        }
    }
    Quality {
        mean_shared_points,
        mean_view_angle_deg,
        mean_footprint_overlap,
        group_sizes: groups.iter().map(Vec::len).collect(),
        images_in_no_group: seen.iter().filter(|&&c| c == 0).count(),
        images_in_several_groups: seen.iter().filter(|&&c| c > 1).count(),
    }
}
