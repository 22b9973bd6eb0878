//! Image clustering (`cluster`): loading a COLMAP model or a CSV of poses,
//! grouping its images, and copying out the groups as image ids.

use std::ffi::c_char;
use std::path::Path;

use super::status::*;
use crate::cluster::{self, ClusterSettings, Grouping, Method, Model, ModelSource, Plane, Target, colmap};

/// A loaded image model (a COLMAP reconstruction or a CSV of poses).
/// Opaque; immutable once loaded, safe to use from many threads at once
/// through `const vp4d_image_model*`.
pub struct vp4d_image_model {
    model: Model,
}

/// A grouping of a model's images (`vp4d_cluster_run`). Opaque; immutable,
/// safe to use from many threads at once through `const vp4d_grouping*`.
/// It holds its own copy of the image ids: the model may be freed first.
pub struct vp4d_grouping {
    grouping: Grouping,
    /// Each group's image ids (`model.images[i].id`), in the group's order.
    group_ids: Vec<Vec<u32>>,
    /// The medoids' image ids; empty when the method has none.
    medoid_ids: Vec<u32>,
}

/// Where a model came from (`vp4d_image_model_info.source`): a COLMAP
/// text model (`cameras.txt`, `images.txt`, optional `points3D.txt`).
pub const VP4D_MODEL_SOURCE_COLMAP_TEXT: u32 = 0;
/// A COLMAP binary model (`cameras.bin`, `images.bin`, optional `points3D.bin`).
pub const VP4D_MODEL_SOURCE_COLMAP_BINARY: u32 = 1;
/// A CSV of poses (image ids are the 0-based row numbers; no tie points).
pub const VP4D_MODEL_SOURCE_CSV: u32 = 2;

/// Clustering methods (`vp4d_cluster_desc.method`): consecutive images in
/// capture order (by image name, then id; CSV rows in file order).
pub const VP4D_CLUSTER_SEQUENCE: u32 = 0;
/// Cells of a square grid on the ground plane over the camera positions.
/// The plane is given or fitted to the tie points; without tie points, the
/// plane across the images' mean viewing direction is used.
pub const VP4D_CLUSTER_GRID: u32 = 1;
/// K-medoids on where each image's centre ray meets the ground plane.
/// Needs a ground plane: given, or fitted to the tie points.
pub const VP4D_CLUSTER_RAY_GROUND: u32 = 2;
/// K-medoids on the SfM tie points two images share (the default; needs
/// tie points, so not for CSV input).
pub const VP4D_CLUSTER_SHARED_POINTS: u32 = 3;

/// Counts of a model, from `vp4d_image_model_get_info`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_image_model_info {
    /// `sizeof(vp4d_image_model_info)`, set by the caller.
    pub struct_size: u32,
    /// `VP4D_MODEL_SOURCE_*`.
    pub source: u32,
    /// Registered images.
    pub images: u32,
    /// Cameras (intrinsics shared by images).
    pub cameras: u32,
    /// SfM tie points (0 without `points3D` and for CSV input).
    pub points: u64,
}

/// Options of `vp4d_cluster_run`; fill with `vp4d_cluster_desc_init`, then
/// set exactly one of `size` and `clusters`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_cluster_desc {
    /// `sizeof(vp4d_cluster_desc)`.
    pub struct_size: u32,
    /// `VP4D_CLUSTER_*` (default `VP4D_CLUSTER_SHARED_POINTS`).
    pub method: u32,
    /// Groups of exactly this many images, within 1..=images (groups may
    /// overlap, and a few images may be in none; see each method); 0 when
    /// `clusters` is set. Default 0.
    pub size: u32,
    /// This many clusters, within 1..=images, that partition the images
    /// (grid: empty cells give none, so there can be fewer); 0 when `size`
    /// is set. Default 0.
    pub clusters: u32,
    /// Seed of the K-medoids initialisation and of the ground-plane fit
    /// (default 0): the same seed gives the same grouping.
    pub seed: u64,
    /// 1: use `ground` as the ground plane; 0 (default): fit one to the
    /// tie points (none without at least 3 of them: ray-ground then fails,
    /// grid uses the plane across the mean viewing direction).
    pub has_ground: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// The ground plane `a x + b y + c z + d = 0` as `{a, b, c, d}`, in the
    /// model's world frame: finite, `(a, b, c)` non-zero (any length; its
    /// sign does not matter). Read only when `has_ground` is 1.
    pub ground: [f64; 4],
}

/// A grouping's counts and quality measures, from `vp4d_grouping_get_info`.
/// The means are over the groups of two or more images, of every pair of
/// images in a group.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_grouping_info {
    /// `sizeof(vp4d_grouping_info)`, set by the caller.
    pub struct_size: u32,
    /// The `VP4D_CLUSTER_*` method that made it.
    pub method: u32,
    /// Number of groups (indices 0..groups of `vp4d_grouping_get_group`).
    pub groups: u32,
    /// 1: `vp4d_grouping_get_medoids` gives one medoid per group
    /// (ray-ground, shared-points); 0: none (sequence, grid).
    pub has_medoids: u32,
    /// 1: `mean_shared_points` is set (the model has tie points); 0: it is 0.
    pub has_shared_points: u32,
    /// 1: `mean_footprint_overlap` is set (there was a ground plane); 0: it is 0.
    pub has_footprint_overlap: u32,
    /// 1: `ground` holds the ground plane used (given or fitted); 0: there
    /// was none, and `ground` is zeros.
    pub has_ground: u32,
    /// Images in no group.
    pub images_in_no_group: u32,
    /// Images in more than one group.
    pub images_in_several_groups: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Mean number of tie points two images of a group share.
    pub mean_shared_points: f64,
    /// Mean angle between the viewing directions of two images of a group, degrees.
    pub mean_view_angle_deg: f64,
    /// Mean intersection over union of the ground footprints of two images
    /// of a group, within [0, 1].
    pub mean_footprint_overlap: f64,
    /// The ground plane `{a, b, c, d}` (`a x + b y + c z + d = 0`, `(a, b, c)`
    /// the unit normal towards the cameras).
    pub ground: [f64; 4],
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_image_model_info {
    const NAME: &'static str = "vp4d_image_model_info";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_cluster_desc {
    const NAME: &'static str = "vp4d_cluster_desc";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_grouping_info {
    const NAME: &'static str = "vp4d_grouping_info";
}
// What the impls above rest on, and the layouts tests/c/cluster.c asserts
// on the C side.
const _: () = {
    use std::mem::{offset_of, size_of};
    let _: fn(&vp4d_image_model_info) -> u32 = |s| s.struct_size;
    let _: fn(&vp4d_cluster_desc) -> u32 = |s| s.struct_size;
    let _: fn(&vp4d_grouping_info) -> u32 = |s| s.struct_size;
    assert!(offset_of!(vp4d_image_model_info, struct_size) == 0);
    assert!(offset_of!(vp4d_cluster_desc, struct_size) == 0);
    assert!(offset_of!(vp4d_grouping_info, struct_size) == 0);
    assert!(size_of::<vp4d_image_model_info>() == 24 && offset_of!(vp4d_image_model_info, points) == 16);
    assert!(size_of::<vp4d_cluster_desc>() == 64 && offset_of!(vp4d_cluster_desc, seed) == 16);
    assert!(offset_of!(vp4d_cluster_desc, has_ground) == 24 && offset_of!(vp4d_cluster_desc, ground) == 32);
    assert!(size_of::<vp4d_grouping_info>() == 96 && offset_of!(vp4d_grouping_info, images_in_no_group) == 28);
    assert!(offset_of!(vp4d_grouping_info, mean_shared_points) == 40);
    assert!(offset_of!(vp4d_grouping_info, ground) == 64);
};

// The header's thread rules: models and groupings are shared between
// threads through `const` pointers.
const _: () = {
    const fn shared<T: Send + Sync>() {}
    shared::<vp4d_image_model>();
    shared::<vp4d_grouping>();
};

fn method_code(m: Method) -> u32 {
    match m {
        Method::Sequence => VP4D_CLUSTER_SEQUENCE,
        Method::Grid => VP4D_CLUSTER_GRID,
        Method::RayGround => VP4D_CLUSTER_RAY_GROUND,
        Method::SharedPoints => VP4D_CLUSTER_SHARED_POINTS,
    }
}

fn default_desc() -> vp4d_cluster_desc {
    vp4d_cluster_desc {
        struct_size: std::mem::size_of::<vp4d_cluster_desc>() as u32,
        method: VP4D_CLUSTER_SHARED_POINTS,
        size: 0,
        clusters: 0,
        seed: 0,
        has_ground: 0,
        reserved: 0,
        ground: [0.0; 4],
    }
}

/// The model behind a handle argument named `model`.
///
/// # Safety
///
/// `m` is NULL or a live image-model handle (header rule "handle").
unsafe fn model_ref<'a>(m: *const vp4d_image_model) -> Result<&'a Model, Failure> {
    // SAFETY: a non-NULL `m` is a live handle from vp4d_image_model_load,
    // never written after it was made (this function's contract).
    unsafe { ref_arg(m, "model") }.map(|m| &m.model)
}

/// The grouping behind a handle argument named `grouping`.
///
/// # Safety
///
/// `g` is NULL or a live grouping handle (header rule "handle").
unsafe fn grouping_ref<'a>(g: *const vp4d_grouping) -> Result<&'a vp4d_grouping, Failure> {
    // SAFETY: a non-NULL `g` is a live handle from vp4d_cluster_run, never
    // written after it was made (this function's contract).
    unsafe { ref_arg(g, "grouping") }
}

/// Loads an image model into `*out`: `path` is a COLMAP sparse model
/// directory (text or binary, detected; binary when both are there; the
/// images taken in capture order: by name, then id) or a `.csv` file of
/// poses. `path` is a NUL-terminated UTF-8 path, read during the call only.
/// Returns IO for a missing file or a directory without a model (the
/// message says what it looked for), PARSE for malformed files,
/// INVALID_ARGUMENT for values out of their domain (a non-unit quaternion,
/// a track naming an unknown image), UNSUPPORTED for camera models without
/// a pinhole part. On success `*out` owns a new model: free it with
/// `vp4d_image_model_free`; on failure `*out` is untouched. Blocks the
/// calling thread while it reads; thread-safe: any thread may load models.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_image_model_load(path: *const c_char, out: *mut *mut vp4d_image_model) -> vp4d_status {
    guard(|| {
        // SAFETY: `path` is NULL or a NUL-terminated string the host does not
        // change during the call (header rule "string").
        let path = unsafe { cstr_arg(path, "path") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // `path` (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let path = path.to_str().map_err(|_| invalid("path is not UTF-8".into()))?;
        let model = colmap::load(Path::new(path))?;
        new_handle(out, vp4d_image_model { model });
        Ok(())
    })
}

/// Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
/// rest is written on success) with the model's counts and source.
/// Thread-safe on a shared model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_image_model_get_info(
    model: *const vp4d_image_model,
    info: *mut vp4d_image_model_info,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `model` is NULL or a live image-model handle (header rule "handle").
        let m = unsafe { model_ref(model) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_image_model_info of
        // its struct_size (header rules "out" and "struct_size").
        unsafe { check_out(info, "info") }?;
        // SAFETY: `info` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe {
            write_out(
                info,
                "info",
                vp4d_image_model_info {
                    struct_size: std::mem::size_of::<vp4d_image_model_info>() as u32,
                    source: match m.source {
                        ModelSource::ColmapText => VP4D_MODEL_SOURCE_COLMAP_TEXT,
                        ModelSource::ColmapBinary => VP4D_MODEL_SOURCE_COLMAP_BINARY,
                        ModelSource::Csv => VP4D_MODEL_SOURCE_CSV,
                    },
                    // Image and camera ids are u32 and unique, so the counts fit.
                    images: m.images.len() as u32,
                    cameras: m.cameras.len() as u32,
                    points: m.points.len() as u64,
                },
            )
        }
    })
}

/// Frees a model. NULL is a no-op. No other call may use it during or
/// after this call; groupings made from it stay valid (they hold their own
/// copies of the image ids).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_image_model_free(model: *mut vp4d_image_model) {
    // SAFETY: `model` is NULL or a handle from vp4d_image_model_load that
    // the host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(model) }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: shared-points, seed 0, the ground plane fitted to the tie
/// points, and neither `size` nor `clusters` set (`vp4d_cluster_run`
/// needs exactly one of them). Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_cluster_desc_init(desc: *mut vp4d_cluster_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_cluster_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

/// The Rust settings of a C desc, every field checked and named.
fn settings(d: &vp4d_cluster_desc) -> Result<ClusterSettings, Failure> {
    let method = match d.method {
        VP4D_CLUSTER_SEQUENCE => Method::Sequence,
        VP4D_CLUSTER_GRID => Method::Grid,
        VP4D_CLUSTER_RAY_GROUND => Method::RayGround,
        VP4D_CLUSTER_SHARED_POINTS => Method::SharedPoints,
        other => {
            return Err(invalid(format!(
                "desc.method = {other}: expected VP4D_CLUSTER_SEQUENCE (0), _GRID (1), _RAY_GROUND (2) or \
                 _SHARED_POINTS (3)"
            )));
        }
    };
    let target = match (d.size, d.clusters) {
        (0, 0) => {
            let why = "set exactly one of them (a group size or a cluster count)";
            return Err(invalid(format!("desc.size = 0 and desc.clusters = 0: {why}")));
        }
        (s, 0) => Target::Size(s as usize),
        (0, k) => Target::Clusters(k as usize),
        (s, k) => {
            return Err(invalid(format!(
                "desc.size = {s} and desc.clusters = {k}: set exactly one of them, the other 0"
            )));
        }
    };
    if d.reserved != 0 {
        return Err(invalid(format!("desc.reserved = {}: must be 0", d.reserved)));
    }
    let ground = match d.has_ground {
        0 => None,
        1 => {
            if let Some((i, v)) = d.ground.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(invalid(format!("desc.ground[{i}] = {v}: the plane's coefficients must be finite")));
            }
            let [a, b, c, e] = d.ground;
            Some(Plane::from_coefficients(a, b, c, e).map_err(|e| e.at("desc"))?)
        }
        other => return Err(invalid(format!("desc.has_ground = {other}: expected 0 or 1"))),
    };
    Ok(ClusterSettings { method, target, seed: d.seed, ground })
}

/// A clustering error in the C names: the desc's fields, and how to give
/// a ground plane here rather than on the command line.
fn c_names(e: crate::Error) -> crate::Error {
    match e.field() {
        "size" | "clusters" => e.at("desc"),
        "ground" => {
            let message =
                e.message().replace("(--ground a,b,c,d)", "(--ground)").replace("(--ground)", "(desc.has_ground = 1)");
            e.at("desc").with_message(message)
        }
        _ => e,
    }
}

/// Groups the images of `model` by `desc->method` into `*out` (owned by
/// the caller, free with `vp4d_grouping_free`). `desc` must not be NULL
/// (exactly one of `size` and `clusters` is needed); it is read during the
/// call only. Returns INVALID_ARGUMENT, naming the field and its value, for
/// a bad desc (an unknown method, both or neither of `size` and
/// `clusters`, either above the model's image count, a ground plane that
/// is not finite or has a zero normal) and for a model the method cannot
/// group (shared-points without tie points; ray-ground without tie points
/// to fit a ground plane to and none given; more than 10,000 images). On failure
/// `*out` is untouched. Deterministic for a given model, desc and seed.
/// Blocks the calling thread (K-medoids: milliseconds for hundreds of
/// images, seconds or more for thousands; the shared-point counts take
/// images^2 x 4 bytes of memory) and uses only that thread; thread-safe on
/// a shared model, which the result does not depend on afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_cluster_run(
    model: *const vp4d_image_model,
    desc: *const vp4d_cluster_desc,
    out: *mut *mut vp4d_grouping,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `model` is NULL or a live image-model handle (header rule "handle").
        let m = unsafe { model_ref(model) }?;
        // SAFETY: `desc` is NULL or a vp4d_cluster_desc with struct_size
        // set, whole when that is its size, unchanged during the call
        // (header rules "in" and "struct_size").
        let d = unsafe { read_desc(desc, "desc", default_desc()) }?;
        // SAFETY: `out` is NULL or writable for a pointer, apart from `desc`
        // (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        let settings = settings(&d)?;
        let grouping = cluster::cluster(m, &settings).map_err(c_names)?;
        let id = |i: &usize| m.images[*i].id;
        let group_ids = grouping.groups.iter().map(|g| g.iter().map(id).collect()).collect();
        let medoid_ids = grouping.medoids.as_ref().map(|v| v.iter().map(id).collect()).unwrap_or_default();
        new_handle(out, vp4d_grouping { grouping, group_ids, medoid_ids });
        Ok(())
    })
}

/// Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
/// rest is written on success) with the grouping's counts and quality
/// measures. Thread-safe on a shared grouping.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_grouping_get_info(
    grouping: *const vp4d_grouping,
    info: *mut vp4d_grouping_info,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `grouping` is NULL or a live grouping handle (header rule "handle").
        let g = unsafe { grouping_ref(grouping) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_grouping_info of
        // its struct_size (header rules "out" and "struct_size").
        unsafe { check_out(info, "info") }?;
        let gr = &g.grouping;
        let q = &gr.quality;
        let ground = gr.ground.map(|p| [p.normal.x, p.normal.y, p.normal.z, -p.normal.dot(p.point)]);
        // SAFETY: `info` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe {
            write_out(
                info,
                "info",
                vp4d_grouping_info {
                    struct_size: std::mem::size_of::<vp4d_grouping_info>() as u32,
                    method: method_code(gr.method),
                    groups: gr.groups.len() as u32,
                    has_medoids: gr.medoids.is_some() as u32,
                    has_shared_points: q.mean_shared_points.is_some() as u32,
                    has_footprint_overlap: q.mean_footprint_overlap.is_some() as u32,
                    has_ground: ground.is_some() as u32,
                    // At most 10,000 images (cluster::MAX_IMAGES).
                    images_in_no_group: q.images_in_no_group as u32,
                    images_in_several_groups: q.images_in_several_groups as u32,
                    reserved: 0,
                    mean_shared_points: q.mean_shared_points.unwrap_or(0.0),
                    mean_view_angle_deg: q.mean_view_angle_deg,
                    mean_footprint_overlap: q.mean_footprint_overlap.unwrap_or(0.0),
                    ground: ground.unwrap_or([0.0; 4]),
                },
            )
        }
    })
}

/// The image ids (COLMAP image ids; for CSV input the 0-based row
/// numbers) of group `index` (0 <= index < `vp4d_grouping_info.groups`),
/// in capture order, into `ids` (caller-owned, capacity `cap`;
/// NULL when `cap` is 0); `*len` = the group's size; BUFFER_TOO_SMALL if
/// `cap` is less (call with `cap` 0 to ask for the length). OUT_OF_RANGE,
/// with `*len` untouched, for a group the grouping does not have.
/// Thread-safe on a shared grouping.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_grouping_get_group(
    grouping: *const vp4d_grouping,
    index: u32,
    ids: *mut u32,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `grouping` is NULL or a live grouping handle (header rule "handle").
        let g = unsafe { grouping_ref(grouping) }?;
        let group = g
            .group_ids
            .get(index as usize)
            .ok_or_else(|| out_of_range(format!("index = {index}: the grouping has {} groups", g.group_ids.len())))?;
        // SAFETY: `ids` is NULL or has `cap` writable u32 and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule
        // "out").
        unsafe { copy_out(group, ids, cap, len, "image ids") }
    })
}

/// The image ids of the groups' medoids, one per group in group order
/// (medoid `i` is in group `i`), into `ids` (caller-owned, capacity `cap`;
/// NULL when `cap` is 0); `*len` = their number; BUFFER_TOO_SMALL if `cap`
/// is less. A method without medoids (sequence, grid;
/// `vp4d_grouping_info.has_medoids` 0) is not an error: OK with `*len` 0.
/// Thread-safe on a shared grouping.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_grouping_get_medoids(
    grouping: *const vp4d_grouping,
    ids: *mut u32,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `grouping` is NULL or a live grouping handle (header rule "handle").
        let g = unsafe { grouping_ref(grouping) }?;
        // SAFETY: `ids` is NULL or has `cap` writable u32 and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule
        // "out").
        unsafe { copy_out(&g.medoid_ids, ids, cap, len, "image ids") }
    })
}

/// Frees a grouping. NULL is a no-op. No other call may use it during or
/// after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_grouping_free(grouping: *mut vp4d_grouping) {
    // SAFETY: `grouping` is NULL or a handle from vp4d_cluster_run that the
    // host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(grouping) }
}
