//! The C ABI driven from Rust, structure-aware: a world built call by call
//! (`vp4d_world_builder_*`: height map, box and cylinder actors, mesh
//! actors, set meshes, drones) with arbitrary values, counts, struct sizes
//! and NULLs, then `vp4d_world_get_info`, a coverage engine and its queries,
//! a small plan with its accessors, JSON and smoothing, and the two
//! evaluation calls. No call may return `VP4D_STATUS_PANIC` (a caught panic
//! is a bug), a failing call must say why, and everything made is freed.
//!
//! The harness keeps every pointer honest: an array's length is the length
//! of the buffer passed, except for claims the ABI documents as refused by
//! their count before anything is read (a mesh of 0 or more than
//! `VP4D_MAX_SET_TRIANGLES` triangles, `nx * ny` overflowing). Sizes are
//! kept small where they drive the work (plans run only on maps and
//! horizons that keep one input well under 100 ms).
#![no_main]

use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use vp4d::ffi::*;
use vp4d_fuzz::{Count, Num, count, num};

/// Every struct handed to vp4d sits at the front of one of these, so that a
/// `struct_size` larger than the struct still tells the truth about the
/// memory behind the pointer.
#[repr(C)]
struct Padded<T> {
    value: T,
    pad: [u8; 64],
}

fn padded<T>(value: T) -> Box<Padded<T>> {
    Box::new(Padded { value, pad: [0; 64] })
}

/// A `struct_size`: mostly the right one, sometimes 0, 4 bytes short or
/// longer than the struct (the padding behind it is real).
fn size_of_sel<T>(sel: u8) -> u32 {
    let exact = std::mem::size_of::<T>() as u32;
    match sel % 16 {
        0 => 0,
        1 => exact - 4,
        2 => exact + 64,
        3 => exact + 8,
        _ => exact,
    }
}

/// Sets the `struct_size` that every struct of the ABI starts with.
fn set_size<T>(b: &mut Padded<T>, size: u32) {
    // SAFETY: every T here is a #[repr(C)] struct of the ABI whose first
    // field is `struct_size: u32`; `b.value` is a live, aligned T.
    unsafe { (&raw mut b.value).cast::<u32>().write(size) };
}

fn get_size<T>(b: &Padded<T>) -> u32 {
    // SAFETY: as in set_size; reading the first field.
    unsafe { (&raw const b.value).cast::<u32>().read() }
}

/// An input struct with the `struct_size` that `sel` picks; with 8 bytes
/// past the struct (`sel % 16 == 3`), the first of them is not 0: a newer
/// header's field this library does not know, which it must refuse.
fn sized_in<T>(value: T, sel: u8) -> Box<Padded<T>> {
    let mut b = padded(value);
    set_size(&mut b, size_of_sel::<T>(sel));
    if sel % 16 == 3 {
        b.pad[0] = 0x5a;
    }
    b
}

/// Whether `sized_in` made the struct one the call must refuse.
fn refused_size<T>(b: &Padded<T>, null: bool) -> bool {
    !null && ((get_size(b) as usize) < std::mem::size_of::<T>() || b.pad[0] != 0)
}

/// An output struct of `T` whose caller asks for `size` bytes: every byte
/// but `struct_size` holds a marker, so that `check_filled` can see what
/// was written.
fn out_struct<T: Default>(size: u32) -> Box<Padded<T>> {
    let mut b = padded(T::default());
    // SAFETY: `b.value` is size_of::<T>() writable bytes; any byte is a
    // valid value of these plain structs' integer and float fields.
    unsafe { std::ptr::write_bytes((&raw mut b.value).cast::<u8>(), 0xcd, std::mem::size_of::<T>()) };
    set_size(&mut b, size);
    b
}

/// After a call that fills `b` (asked for `asked` bytes): nothing past the
/// smaller of `asked` and the library's size was written, on success
/// `struct_size` says how many bytes were, and on failure nothing was.
fn check_filled<T>(b: &Padded<T>, asked: u32, status: vp4d_status, call: &str) {
    let own = std::mem::size_of::<T>();
    assert!(b.pad.iter().all(|&x| x == 0), "{call} wrote past the caller's {own}-byte struct");
    let filled = if status == VP4D_STATUS_OK { (asked as usize).min(own) } else { 4 };
    // SAFETY: `b.value` is size_of::<T>() readable bytes.
    let bytes = unsafe { std::slice::from_raw_parts((&raw const b.value).cast::<u8>(), own) };
    assert!(bytes[filled.max(4)..].iter().all(|&x| x == 0xcd), "{call} wrote past struct_size = {asked}");
    let want = if status == VP4D_STATUS_OK { filled as u32 } else { asked };
    assert_eq!(get_size(b), want, "{call}: struct_size after the call");
}

/// Fills an output struct three times, reusing it as callers do (each
/// call sees the `struct_size` the last one wrote back): never a byte past
/// the caller's size. The status of the first call.
fn fill3<T: Default>(
    asked: u32,
    call: &str,
    mut f: impl FnMut(*mut T) -> vp4d_status,
) -> (vp4d_status, Box<Padded<T>>) {
    let mut b = out_struct::<T>(asked);
    let first = f(&mut b.value);
    check_filled(&b, asked, first, call);
    for _ in 0..2 {
        let again = get_size(&b);
        let s = f(&mut b.value);
        assert_eq!(s, first, "{call} reused gave another status");
        check_filled(&b, again, s, call);
    }
    (first, b)
}

/// The pointer to a padded struct, or NULL.
fn ptr_or_null<T>(b: &Padded<T>, null: bool) -> *const T {
    if null { std::ptr::null() } else { &b.value }
}

/// Checks a status: a known one, and a failure leaves a message. (Under
/// libFuzzer a panic inside vp4d aborts in libfuzzer-sys's panic hook before
/// the C boundary can turn it into PANIC: that abort is the finding, and the
/// PANIC check below holds for a build without the hook.)
fn ok(status: vp4d_status, call: &str) -> bool {
    let message = last_error();
    note(&format!("{call}: {status} {message}"));
    assert_ne!(status, VP4D_STATUS_PANIC, "{call} panicked: {message}");
    if status != VP4D_STATUS_OK {
        assert!(!message.is_empty(), "{call} failed with status {status} and no message");
        // SAFETY: vp4d_status_str returns a static NUL-terminated string.
        let name = unsafe { CStr::from_ptr(vp4d_status_str(status)) };
        assert_ne!(name.to_bytes(), b"VP4D_STATUS_UNKNOWN", "{call}: status {status} is not one of the header's");
    }
    status == VP4D_STATUS_OK
}

/// With `VP4D_FUZZ_TRACE`, prints `what` with the time since the first note.
fn note(what: &str) {
    if trace() {
        static T0: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        let t = T0.get_or_init(std::time::Instant::now).elapsed().as_secs_f64();
        eprintln!("{t:9.3} s {what}");
    }
}

/// `VP4D_FUZZ_TRACE=1` prints every call's status (for reproducing a
/// finding: the last line printed is the call before the one that failed).
fn trace() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("VP4D_FUZZ_TRACE").is_some())
}

fn last_error() -> String {
    let p = vp4d_last_error_message();
    if p.is_null() {
        return String::new();
    }
    // SAFETY: vp4d_last_error_message returns NULL or a NUL-terminated
    // string valid until the next vp4d call on this thread; it is copied
    // out before any other call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

fn cstring(s: &Option<String>) -> Option<CString> {
    s.as_ref().map(|s| CString::new(s.split('\0').next().unwrap_or_default()).expect("no NUL left"))
}

#[derive(Arbitrary, Debug)]
struct Input {
    map: MapIn,
    meshes: Vec<MeshIn>,
    actors: Vec<ActorIn>,
    mesh_actors: Vec<MeshActorIn>,
    drones: Vec<DroneIn>,
    build: BuildIn,
    coverage: Option<CoverageIn>,
    plan: Option<PlanIn>,
    evaluate: Option<EvaluateIn>,
}

#[derive(Arbitrary, Debug)]
struct MapIn {
    nx: Option<Count>,
    ny: Option<Count>,
    cell: Option<Num>,
    origin: Option<(Num, Num)>,
    /// Heights of the first cells (the rest are 0).
    heights: Vec<Num>,
    heights_null: bool,
    horizon: Option<Count>,
    step: Option<Num>,
    out_null: bool,
    desc_null: bool,
    size: u8,
}

#[derive(Arbitrary, Debug)]
struct ActorIn {
    desc_null: bool,
    size: u8,
    shape: u8,
    sides: Option<Count>,
    box_faces: u8,
    name: Option<String>,
    length: Option<Num>,
    width: Option<Num>,
    radius: Option<Num>,
    height: Option<Num>,
    safety: Option<Num>,
    /// Poses of the first steps (the rest stand at the default place).
    poses: Vec<(Num, Num, Num)>,
    /// Trajectory length other than the horizon.
    len: Option<Count>,
    traj_null: bool,
}

#[derive(Arbitrary, Debug)]
struct MeshIn {
    name: Option<String>,
    vertices: Vec<[Num; 3]>,
    indices: Vec<u8>,
    vertex_claim: u8,
    triangle_claim: u8,
}

#[derive(Arbitrary, Debug)]
struct MeshActorIn {
    desc_null: bool,
    size: u8,
    vertices: Vec<[Num; 3]>,
    indices: Vec<u8>,
    vertex_claim: u8,
    triangle_claim: u8,
    face_ids: Option<Vec<u8>>,
    /// 0..=11: poses, 12..=13: placements, 14: neither, 15: both.
    motion: u8,
    steps: Option<Count>,
    poses: Vec<(Num, Num, Num)>,
    placements: Vec<[Num; 7]>,
    safety: Option<Num>,
    name: Option<String>,
}

#[derive(Arbitrary, Debug)]
struct DroneIn {
    desc_null: bool,
    size: u8,
    width: Option<Count>,
    height: Option<Count>,
    principal: Option<(Num, Num)>,
    start: Option<[Num; 4]>,
    corner: u8,
    focal: Option<Num>,
    tilt: Option<Num>,
    speed: Option<Num>,
    yaw_rate: Option<Num>,
    acceleration: Option<Num>,
    safety: Option<Num>,
    yaw_acceleration: Option<Num>,
}

#[derive(Arbitrary, Debug)]
struct BuildIn {
    null_builder_call: bool,
    out_null: bool,
    use_after_build: bool,
    info_size: u8,
    info_null: bool,
}

#[derive(Arbitrary, Debug)]
struct CoverageIn {
    desc_null: bool,
    size: u8,
    backend: u8,
    threads: bool,
    render_scale: Option<Num>,
    out_null: bool,
    name_cap: Option<Count>,
    queries: Vec<QueryIn>,
    batch: Option<BatchIn>,
}

#[derive(Arbitrary, Debug)]
struct QueryIn {
    drone: u8,
    t: u8,
    pose: Option<[Num; 4]>,
    pose_null: bool,
    cap: Option<Count>,
    out_null: bool,
    len_null: bool,
}

#[derive(Arbitrary, Debug)]
struct BatchIn {
    drone: u8,
    items: Vec<(u8, Option<[Num; 4]>)>,
    cap: Option<Count>,
    pixels_null: bool,
    len_null: bool,
}

#[derive(Arbitrary, Debug)]
struct PlanIn {
    desc_null: bool,
    /// 0: v1 size, 1: 0, 2: long, else exact.
    size: u8,
    planner: u8,
    iterations: Option<Count>,
    threads: bool,
    bonus: Option<Num>,
    backend: u8,
    render_scale: Option<Num>,
    /// Cancel after this many progress calls.
    cancel_after: Option<u8>,
    time_budget: Option<Num>,
    focal_weight: Option<Num>,
    nodes: Option<Count>,
    out_null: bool,
    drone: u8,
    /// `VP4D_MOTION_*`, and one past them.
    motion: u8,
    caps: [Option<Count>; 3],
    summary_size: u8,
    smooth: Option<SmoothIn>,
}

#[derive(Arbitrary, Debug)]
struct SmoothIn {
    desc_null: bool,
    size: u8,
    allow_violations: bool,
    catch_up: bool,
    max_speed: Option<Num>,
    max_acceleration: Option<Num>,
    max_yaw_rate: Option<Num>,
    check_interval: Option<Num>,
    sample_rate: Option<Num>,
    drone: u8,
    caps: [Option<Count>; 2],
    violation: Option<Count>,
}

#[derive(Arbitrary, Debug)]
struct EvaluateIn {
    poses: Vec<[Num; 4]>,
    count_off: bool,
    rewards: u8,
    summary_size: u8,
    trajectories: Vec<TrajectoryIn>,
}

/// Width, height, focal length and principal point of a trajectory's camera.
type CameraIn = (Count, Count, Num, Option<(Num, Num)>);

#[derive(Arbitrary, Debug)]
struct TrajectoryIn {
    size: u8,
    drone: u8,
    camera: Option<CameraIn>,
    has_safety: bool,
    safety: Option<Num>,
    poses: Vec<[Num; 4]>,
    len: Option<Count>,
    pitch: Option<Vec<Num>>,
}

/// What the harness knows of the world it asked for.
struct Shape {
    nx: usize,
    ny: usize,
    cell: f64,
    origin: (f64, f64),
    horizon: usize,
    /// Pixels of each drone's image.
    pixels: Vec<u64>,
    /// Cells each drone's limits reach in one step (the lattice's moves).
    reach: Vec<f64>,
    starts: Vec<vp4d_pose>,
}

impl Shape {
    /// The centre of cell (i, j), clamped into the map.
    fn cell_centre(&self, i: usize, j: usize) -> (f64, f64) {
        let (i, j) = (i.min(self.nx.max(1) - 1), j.min(self.ny.max(1) - 1));
        (self.origin.0 + (i as f64 + 0.5) * self.cell, self.origin.1 + (j as f64 + 0.5) * self.cell)
    }

    /// Whether planning and evaluating this world stays well under 100 ms.
    fn small(&self) -> bool {
        let cells = self.nx * self.ny;
        let work = cells * self.horizon * self.pixels.len().max(1);
        // Each cell a drone reaches in one step is a move to plan: a reach of
        // hundreds of cells makes a slow plan, however small the map.
        let short = self.reach.iter().all(|&r| r <= 8.0);
        cells <= 64 && self.horizon <= 6 && work <= 600 && short && self.pixels.iter().all(|&p| p <= 64 * 48)
    }
}

/// Vertices and triangles of a mesh input, with the counts to claim:
/// honest mostly, sometimes a count the ABI refuses before reading.
fn mesh_arrays(
    vertices: &[[Num; 3]],
    indices: &[u8],
    vclaim: u8,
    tclaim: u8,
    max: usize,
) -> (Vec<f64>, usize, Vec<u32>, usize) {
    let mut v: Vec<f64> = vertices.iter().take(24).flat_map(|p| p.map(|c| c.0)).collect();
    let mut ix: Vec<u32> = Vec::new();
    if v.len() < 9 {
        // A default tetrahedron of 1 m.
        v = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        ix = vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    }
    let nv = v.len() / 3;
    if !indices.is_empty() {
        ix = indices.iter().take(36).map(|&b| if b >= 250 { u32::from(b) } else { u32::from(b) % nv as u32 }).collect();
        ix.truncate(ix.len() / 3 * 3);
    }
    let nt = ix.len() / 3;
    let vcount = match vclaim % 16 {
        14 => 0,
        15 => usize::MAX,
        _ => nv,
    };
    let tcount = match tclaim % 16 {
        14 => 0,
        15 => max + 1,
        _ => nt,
    };
    // An honest triangle count with a refused vertex count reads nothing;
    // the other way round neither (counts are checked first).
    (v, vcount, ix, tcount)
}

fn build(inp: &Input, shape: &mut Shape) -> Option<*mut vp4d_world> {
    let m = &inp.map;
    let nx = count(m.nx, 5) as usize;
    let ny = count(m.ny, 5) as usize;
    let horizon = count(m.horizon, 3);
    // An honest height array, or for a cell count no buffer could hold, a
    // one-element one that the ABI refuses by the count alone.
    let (nx, ny, n) = match nx.checked_mul(ny) {
        Some(n) if n <= 1024 => (nx, ny, n),
        Some(n) if n > 1 << 28 => (nx, ny, 1),
        None => (nx, ny, 1),
        Some(_) => (nx.min(32), ny.min(32), nx.min(32) * ny.min(32)),
    };
    let mut heights = vec![0.0f64; n.max(1)];
    for (h, v) in heights.iter_mut().zip(&m.heights) {
        *h = v.0;
    }
    shape.nx = nx;
    shape.ny = ny;
    shape.cell = num(m.cell, 1.0);
    shape.origin = m.origin.map_or((0.0, 0.0), |(a, b)| (a.0, b.0));
    shape.horizon = horizon as usize;
    let mut builder: *mut vp4d_world_builder = null_mut();
    // NULL heights are a flat map, which the library allocates: only for an
    // honest cell count, so that it stays small.
    let hp = if m.heights_null && nx.checked_mul(ny) == Some(n) { null() } else { heights.as_ptr() };
    let outp = if m.out_null { null_mut() } else { &mut builder as *mut _ };
    let desc = sized_in(
        vp4d_world_builder_desc {
            struct_size: 0,
            map_nx: u32::try_from(nx).unwrap_or(u32::MAX),
            map_ny: u32::try_from(ny).unwrap_or(u32::MAX),
            steps: u32::try_from(horizon).unwrap_or(u32::MAX),
            heights: hp,
            cell_size: shape.cell,
            origin_x: shape.origin.0,
            origin_y: shape.origin.1,
            step_seconds: num(m.step, 1.0),
        },
        m.size,
    );
    // SAFETY: `desc` is NULL or a padded struct of at least struct_size
    // readable bytes; its `heights` is NULL or holds map_nx * map_ny doubles
    // unless that count is one the call refuses before reading; `outp` is
    // NULL or a local pointer.
    let s = unsafe { vp4d_world_builder_new(ptr_or_null(&desc, m.desc_null), outp) };
    if refused_size(&desc, m.desc_null) {
        assert_ne!(s, VP4D_STATUS_OK, "vp4d_world_builder_new took a bad struct_size");
    }
    if !ok(s, "vp4d_world_builder_new") {
        return None;
    }
    assert!(!builder.is_null());

    for mesh in inp.meshes.iter().take(3) {
        let (v, vc, ix, tc) = mesh_arrays(
            &mesh.vertices,
            &mesh.indices,
            mesh.vertex_claim,
            mesh.triangle_claim,
            VP4D_MAX_SET_TRIANGLES as usize,
        );
        let name = cstring(&mesh.name);
        // SAFETY: `builder` is live; `v` and `ix` hold the claimed counts
        // (x3) unless a count is one the call refuses first; `name` is NULL
        // or a NUL-terminated string that outlives the call.
        let s = unsafe {
            vp4d_world_builder_add_mesh(
                builder,
                name.as_ref().map_or(null(), |c| c.as_ptr()),
                v.as_ptr(),
                vc,
                ix.as_ptr(),
                tc,
            )
        };
        ok(s, "vp4d_world_builder_add_mesh");
    }

    let place = shape.cell_centre(nx / 2, ny / 2);
    for a in inp.actors.iter().take(3) {
        let len = (count(a.len, horizon) as usize).min(64);
        let traj: Vec<vp4d_pose2> = (0..len)
            .map(|k| match a.poses.get(k) {
                Some(&(x, y, yaw)) => vp4d_pose2 { x: x.0, y: y.0, yaw: yaw.0 },
                None => vp4d_pose2 { x: place.0, y: place.1, yaw: 0.1 * k as f64 },
            })
            .collect();
        let name = cstring(&a.name);
        let desc = sized_in(
            vp4d_actor_desc {
                struct_size: 0,
                shape: u32::from(a.shape % 3),
                sides: count(a.sides, 6) as u32,
                box_faces: u32::from(a.box_faces % 3),
                length: num(a.length, 1.0),
                width: num(a.width, 1.0),
                radius: num(a.radius, 0.5),
                height: num(a.height, 2.0),
                safety_radius: num(a.safety, 0.0),
                poses: if a.traj_null { null() } else { traj.as_ptr() },
                steps: len,
                name: name.as_ref().map_or(null(), |c| c.as_ptr()),
            },
            a.size,
        );
        // SAFETY: `builder` is live; `desc` is NULL or a padded struct with
        // at least struct_size readable bytes, whose poses are NULL or
        // `len` poses and whose name is NULL or a NUL-terminated string.
        let s = unsafe { vp4d_world_builder_add_actor(builder, ptr_or_null(&desc, a.desc_null)) };
        if refused_size(&desc, a.desc_null) {
            assert_ne!(s, VP4D_STATUS_OK, "vp4d_world_builder_add_actor took a bad struct_size");
        }
        ok(s, "vp4d_world_builder_add_actor");
    }

    for a in inp.mesh_actors.iter().take(2) {
        let (v, vc, ix, tc) = mesh_arrays(
            &a.vertices,
            &a.indices,
            a.vertex_claim,
            a.triangle_claim,
            VP4D_MAX_MESH_ACTOR_TRIANGLES as usize,
        );
        // Face ids only with an honest triangle count (they are read).
        let face_ids: Option<Vec<u32>> = a.face_ids.as_ref().filter(|_| tc == ix.len() / 3).map(|ids| {
            let mut f: Vec<u32> = ids.iter().take(tc).map(|&b| u32::from(b % 8)).collect();
            f.resize(tc, 0);
            f
        });
        let steps = match a.steps {
            Some(Count(0)) => 0,
            Some(Count(c)) if c > 64 => usize::MAX,
            Some(Count(c)) => c as usize,
            None => (horizon as usize).min(64),
        };
        let honest = steps.min(64);
        let poses: Vec<vp4d_pose2> = (0..honest)
            .map(|k| match a.poses.get(k) {
                Some(&(x, y, yaw)) => vp4d_pose2 { x: x.0, y: y.0, yaw: yaw.0 },
                None => vp4d_pose2 { x: place.0, y: place.1, yaw: 0.0 },
            })
            .collect();
        let placements: Vec<f64> = (0..honest)
            .flat_map(|k| match a.placements.get(k) {
                Some(p) => p.map(|c| c.0),
                None => [place.0, place.1, 0.0, 0.0, 0.0, 0.0, 1.0],
            })
            .collect();
        let (pp, lp) = match a.motion % 16 {
            0..=11 => (poses.as_ptr(), null()),
            12 | 13 => (null(), placements.as_ptr()),
            14 => (null(), null()),
            _ => (poses.as_ptr(), placements.as_ptr()),
        };
        // A step count past the arrays only where the call refuses it by
        // the count (placements: 7 * steps overflows).
        let steps = if steps == usize::MAX && lp.is_null() { honest } else { steps };
        let name = cstring(&a.name);
        // Every other actor deforms (its vertices at every step, the mesh's
        // own moved a little per step), where the step count is the one
        // the frames were made for.
        let deform = a.motion & 32 != 0 && steps == honest;
        let frames: Vec<f64> = if deform {
            (0..steps).flat_map(|k| v.iter().map(move |c| c + 0.01 * k as f64)).collect()
        } else {
            Vec::new()
        };
        let names: Vec<CString> =
            (0..face_ids.as_ref().map_or(tc, |f| f.iter().map(|&i| i as usize + 1).max().unwrap_or(0)))
                .map(|k| CString::new(format!("part{k}")).expect("no NUL"))
                .collect();
        let name_ptrs: Vec<*const c_char> = names.iter().map(|c| c.as_ptr()).collect();
        let named = deform && a.motion & 64 != 0;
        let desc = sized_in(
            vp4d_mesh_actor_desc {
                struct_size: 0,
                reserved: 0,
                vertices: if deform { null() } else { v.as_ptr() },
                vertex_count: vc,
                indices: ix.as_ptr(),
                triangle_count: tc,
                face_ids: face_ids.as_ref().map_or(null(), |f| f.as_ptr()),
                poses: pp,
                placements: lp,
                steps,
                safety_radius: num(a.safety, 0.0),
                name: name.as_ref().map_or(null(), |c| c.as_ptr()),
                frames: if deform { frames.as_ptr() } else { null() },
                face_names: if named { name_ptrs.as_ptr() } else { null() },
                face_count: if named { name_ptrs.len() } else { 0 },
            },
            a.size,
        );
        // SAFETY: `builder` is live; `desc` is NULL or a padded struct whose
        // arrays hold what it states (counts the call refuses first apart).
        let s = unsafe { vp4d_world_builder_add_mesh_actor(builder, ptr_or_null(&desc, a.desc_null)) };
        if refused_size(&desc, a.desc_null) {
            assert_ne!(s, VP4D_STATUS_OK, "vp4d_world_builder_add_mesh_actor took a bad struct_size");
        }
        ok(s, "vp4d_world_builder_add_mesh_actor");
    }

    for d in inp.drones.iter().take(3) {
        let corner = shape.cell_centre(
            if d.corner & 1 == 0 { 0 } else { nx.saturating_sub(1) },
            if d.corner & 2 == 0 { 0 } else { ny.saturating_sub(1) },
        );
        let start = d.start.map_or(vp4d_pose { x: corner.0, y: corner.1, z: 3.0, yaw: 0.0 }, |[x, y, z, yaw]| {
            vp4d_pose { x: x.0, y: y.0, z: z.0, yaw: yaw.0 }
        });
        let (w, h) = (count(d.width, 48) as u32, count(d.height, 36) as u32);
        let desc = sized_in(
            vp4d_drone_desc {
                struct_size: 0,
                reserved: 0,
                start,
                camera: vp4d_camera {
                    width: w,
                    height: h,
                    focal_px: num(d.focal, 40.0),
                    cx: d.principal.map_or(0.0, |p| p.0.0),
                    cy: d.principal.map_or(0.0, |p| p.1.0),
                },
                tilt: num(d.tilt, 1.0),
                max_speed: num(d.speed, 1.0),
                max_yaw_rate: num(d.yaw_rate, 1.0),
                max_acceleration: num(d.acceleration, 3.0),
                safety_radius: num(d.safety, 0.0),
                max_yaw_acceleration: num(d.yaw_acceleration, 2.0),
            },
            d.size,
        );
        // SAFETY: `builder` is live; `desc` is NULL or a padded struct.
        let s = unsafe { vp4d_world_builder_add_drone(builder, ptr_or_null(&desc, d.desc_null)) };
        if refused_size(&desc, d.desc_null) {
            assert_ne!(s, VP4D_STATUS_OK, "vp4d_world_builder_add_drone took a bad struct_size");
        }
        if ok(s, "vp4d_world_builder_add_drone") {
            shape.pixels.push(u64::from(w) * u64::from(h));
            let reach = desc.value.max_speed * num(m.step, 1.0) / shape.cell;
            shape.reach.push(if reach.is_nan() { f64::INFINITY } else { reach.abs() });
            shape.starts.push(start);
        }
    }

    let b = &inp.build;
    if b.null_builder_call {
        // SAFETY: a NULL builder is refused; the desc pointer is not read then.
        let s = unsafe { vp4d_world_builder_add_drone(null_mut(), null()) };
        assert_eq!(s, VP4D_STATUS_NULL_ARGUMENT);
        ok(s, "vp4d_world_builder_add_drone(NULL)");
    }
    let mut world: *mut vp4d_world = null_mut();
    let outp = if b.out_null { null_mut() } else { &mut world as *mut _ };
    // SAFETY: `builder` is live and used by this thread only; `outp` is NULL
    // or a local pointer.
    let built = ok(unsafe { vp4d_world_builder_build(builder, outp) }, "vp4d_world_builder_build");
    if b.use_after_build {
        // SAFETY: a used-up builder is still a live handle until freed.
        let s = unsafe { vp4d_world_builder_add_drone(builder, null()) };
        assert_ne!(s, VP4D_STATUS_OK, "a used-up builder took a drone");
        ok(s, "vp4d_world_builder_add_drone after build");
    }
    // SAFETY: `builder` is live and freed once.
    unsafe { vp4d_world_builder_free(builder) };
    if !built {
        return None;
    }
    assert!(!world.is_null());

    let (s, info) =
        fill3::<vp4d_world_info>(size_of_sel::<vp4d_world_info>(b.info_size), "vp4d_world_get_info", |ip| {
            let ip = if b.info_null { null_mut() } else { ip };
            // SAFETY: `world` is live; `ip` is NULL or a padded struct of at
            // least struct_size writable bytes.
            unsafe { vp4d_world_get_info(world, ip) }
        });
    if ok(s, "vp4d_world_get_info") {
        let i = info.value;
        assert_eq!((i.map_nx as usize, i.map_ny as usize), (nx, ny));
        assert_eq!(i.drones as usize, shape.starts.len());
        let index = u32::from(b.info_size / 16) % 5;
        let (s, drone) =
            fill3::<vp4d_drone_desc>(size_of_sel::<vp4d_drone_desc>(b.info_size), "vp4d_world_get_drone", |dp| {
                // SAFETY: `world` is live; `dp` is a padded struct of at least
                // its struct_size writable bytes.
                unsafe { vp4d_world_get_drone(world, index, dp) }
            });
        if ok(s, "vp4d_world_get_drone") {
            let c = drone.value.camera;
            assert!(c.width > 0 && c.focal_px > 0.0 && drone.value.max_acceleration > 0.0, "{:?}", drone.value);
        }
    }
    Some(world)
}

fn coverage(c: &CoverageIn, world: *const vp4d_world, shape: &Shape, faces: usize) {
    let mut desc =
        padded(vp4d_coverage_desc { struct_size: 0, backend: 0, threads: 0, reserved: 0, render_scale: 0.0 });
    // SAFETY: `desc` is a writable padded struct.
    desc.value.struct_size = std::mem::size_of::<vp4d_coverage_desc>() as u32;
    assert!(ok(unsafe { vp4d_coverage_desc_init(&mut desc.value) }, "vp4d_coverage_desc_init"));
    desc.value.struct_size = size_of_sel::<vp4d_coverage_desc>(c.size);
    if c.size % 16 == 3 {
        desc.pad[0] = 1;
    }
    desc.value.backend = u32::from(c.backend % 6);
    desc.value.threads = u32::from(c.threads);
    desc.value.render_scale = num(c.render_scale, 0.0);
    let mut engine: *mut vp4d_coverage = null_mut();
    let outp = if c.out_null { null_mut() } else { &mut engine as *mut _ };
    // SAFETY: `world` is live; `desc` is NULL or a padded struct; `outp` is
    // NULL or a local pointer.
    if !ok(unsafe { vp4d_coverage_new(world, ptr_or_null(&desc, c.desc_null), outp) }, "vp4d_coverage_new") {
        return;
    }
    assert!(!engine.is_null());

    let cap = (count(c.name_cap, 256) as usize).min(256);
    let mut name = vec![0 as c_char; cap];
    let mut len = 0usize;
    // SAFETY: `engine` is live; `name` has `cap` writable bytes.
    ok(
        unsafe { vp4d_coverage_get_backend_name(engine, name.as_mut_ptr(), cap, &mut len) },
        "vp4d_coverage_get_backend_name",
    );

    let default_pose = shape.starts.first().copied().unwrap_or_default();
    for q in c.queries.iter().take(4) {
        let pose =
            padded(q.pose.map_or(default_pose, |[x, y, z, yaw]| vp4d_pose { x: x.0, y: y.0, z: z.0, yaw: yaw.0 }));
        let cap = (count(q.cap, faces as u64 + 1) as usize).min(faces + 1);
        let mut out = vec![vp4d_face_coverage::default(); cap];
        let mut len = 0usize;
        let op = if q.out_null { null_mut() } else { out.as_mut_ptr() };
        let lp = if q.len_null { null_mut() } else { &mut len as *mut usize };
        // SAFETY: `engine` is live; the pose is NULL or padded; `op` is NULL
        // or `cap` writable records; `lp` is NULL or a local.
        let s = unsafe {
            vp4d_coverage_query(
                engine,
                u32::from(q.drone % 4),
                u32::from(q.t % 8),
                ptr_or_null(&pose, q.pose_null),
                op,
                cap,
                lp,
            )
        };
        if ok(s, "vp4d_coverage_query") {
            assert!(len <= cap && len <= faces, "{len} records, cap {cap}, {faces} faces");
        }
    }

    if let Some(b) = &c.batch {
        let items: Vec<&(u8, Option<[Num; 4]>)> = b.items.iter().take(4).collect();
        let poses: Vec<vp4d_pose> = items
            .iter()
            .map(|(_, p)| p.map_or(default_pose, |[x, y, z, yaw]| vp4d_pose { x: x.0, y: y.0, z: z.0, yaw: yaw.0 }))
            .collect();
        let steps: Vec<u32> = items.iter().map(|(t, _)| u32::from(t % 8)).collect();
        let need = items.len() * faces;
        let cap = (count(b.cap, need as u64) as usize).min(need + 4);
        let mut pixels = vec![0.0f64; cap];
        let mut len = 0usize;
        let pp = if b.pixels_null { null_mut() } else { pixels.as_mut_ptr() };
        let lp = if b.len_null { null_mut() } else { &mut len as *mut usize };
        // SAFETY: `engine` is live; `poses` and `steps` hold `items.len()`
        // entries; `pp` is NULL or `cap` writable doubles; `lp` NULL or a local.
        let s = unsafe {
            vp4d_coverage_query_batch(
                engine,
                u32::from(b.drone % 4),
                poses.as_ptr(),
                steps.as_ptr(),
                items.len(),
                pp,
                cap,
                lp,
            )
        };
        if ok(s, "vp4d_coverage_query_batch") {
            assert_eq!(len, need);
        }
    }
    // SAFETY: `engine` is live and freed once.
    unsafe { vp4d_coverage_free(engine) };
}

extern "C" fn progress(user: *mut c_void, fraction: f64) -> i32 {
    assert!((0.0..=1.0).contains(&fraction), "progress fraction {fraction}");
    // SAFETY: `user` is the `u32` counter `plan` passes, alive during
    // vp4d_plan_run, which calls this only on its own thread.
    let left = unsafe { &mut *user.cast::<u32>() };
    if *left == 0 {
        return 0;
    }
    *left -= 1;
    1
}

fn plan(p: &PlanIn, world: *const vp4d_world, shape: &Shape) {
    let mut desc = padded(vp4d_plan_desc {
        struct_size: 0,
        planner: 0,
        iterations: 0,
        threads: 0,
        has_stationary_bonus: 0,
        backend: 0,
        stationary_bonus: 0.0,
        render_scale: 0.0,
        progress: None,
        user: null_mut(),
        time_budget_seconds: 0.0,
        focal_weight: 0.0,
        coordinated_nodes: 0,
        motion: 0,
    });
    // SAFETY: `desc` is a writable padded struct.
    desc.value.struct_size = std::mem::size_of::<vp4d_plan_desc>() as u32;
    assert!(ok(unsafe { vp4d_plan_desc_init(&mut desc.value) }, "vp4d_plan_desc_init"));
    let d = &mut desc.value;
    d.struct_size = match p.size % 16 {
        0 => VP4D_PLAN_DESC_SIZE_V1,
        1 => 0,
        2 => std::mem::size_of::<vp4d_plan_desc>() as u32 + 64,
        3 => std::mem::size_of::<vp4d_plan_desc>() as u32 + 8,
        _ => std::mem::size_of::<vp4d_plan_desc>() as u32,
    };
    // A newer header's field this library does not know: refused.
    if p.size % 16 == 3 {
        desc.pad[0] = 1;
    }
    let d = &mut desc.value;
    d.planner = u32::from(p.planner % 10);
    d.motion = u32::from(p.motion % 5);
    d.iterations = (count(p.iterations, 0) % 3) as u32;
    d.threads = u32::from(p.threads);
    d.has_stationary_bonus = u32::from(p.bonus.is_some());
    d.stationary_bonus = num(p.bonus, 0.0);
    d.backend = u32::from(p.backend % 6);
    d.render_scale = num(p.render_scale, 0.0);
    // The formation planner brings its own cameras (4000 x 3000 by
    // default), which the harness cannot keep small otherwise.
    if (d.planner == VP4D_PLANNER_FORMATION || d.planner == VP4D_PLANNER_FORMATION_FLYABLE)
        && (d.render_scale == 0.0 || d.render_scale > 0.02)
    {
        d.render_scale = 0.02;
    }
    // A bad budget is the ABI's to refuse; a good one is kept short.
    d.time_budget_seconds = match p.time_budget {
        Some(Num(t)) if t.is_finite() && t >= 0.0 => t.min(0.02),
        Some(Num(t)) => t,
        None => 0.02,
    };
    d.focal_weight = num(p.focal_weight, 0.0);
    d.coordinated_nodes = (count(p.nodes, 4) % 9) as u32;
    let mut left = u32::from(p.cancel_after.unwrap_or(u8::MAX));
    if p.cancel_after.is_some() {
        d.progress = Some(progress);
        d.user = (&mut left as *mut u32).cast();
    }
    let mut plan: *mut vp4d_plan = null_mut();
    let outp = if p.out_null { null_mut() } else { &mut plan as *mut _ };
    // SAFETY: `world` is live; `desc` is NULL or a padded struct whose
    // callback and `user` (a local counter) stay valid during the call;
    // `outp` is NULL or a local pointer.
    if !ok(unsafe { vp4d_plan_run(world, ptr_or_null(&desc, p.desc_null), outp) }, "vp4d_plan_run") {
        return;
    }
    assert!(!plan.is_null());

    let asked = match p.summary_size % 16 {
        0 => VP4D_PLAN_SUMMARY_SIZE_V1,
        sel => size_of_sel::<vp4d_plan_summary>(sel),
    };
    let (s, _) = fill3::<vp4d_plan_summary>(asked, "vp4d_plan_get_summary", |sp| {
        // SAFETY: `plan` is live; `sp` is a padded struct of at least its
        // struct_size writable bytes.
        unsafe { vp4d_plan_get_summary(plan, sp) }
    });
    ok(s, "vp4d_plan_get_summary");
    // A 0.1 caller's summary: 40 bytes written, and no more when reused.
    let (s, _) = fill3::<vp4d_plan_summary>(VP4D_PLAN_SUMMARY_SIZE_V1, "vp4d_plan_get_summary (v1)", |sp| {
        // SAFETY: as above.
        unsafe { vp4d_plan_get_summary(plan, sp) }
    });
    assert!(ok(s, "vp4d_plan_get_summary (v1)"));

    let steps = shape.horizon;
    let cap = (count(p.caps[0], steps as u64) as usize).min(steps + 2);
    let mut poses = vec![vp4d_pose::default(); cap];
    let mut len = 0usize;
    // SAFETY: `plan` is live; `poses` has `cap` writable poses.
    ok(
        unsafe { vp4d_plan_get_trajectory(plan, u32::from(p.drone % 4), poses.as_mut_ptr(), cap, &mut len) },
        "vp4d_plan_get_trajectory",
    );
    let mut pitch = vec![0.0f64; cap];
    // SAFETY: `plan` is live; `pitch` has `cap` writable doubles.
    let status =
        unsafe { vp4d_plan_get_trajectory_pitch(plan, u32::from(p.drone % 4), pitch.as_mut_ptr(), cap, &mut len) };
    if ok(status, "vp4d_plan_get_trajectory_pitch") {
        assert!(pitch[..len].iter().all(|q| q.abs() <= std::f64::consts::FRAC_PI_2), "{pitch:?}");
    }
    let cap = (count(p.caps[1], steps as u64) as usize).min(steps + 2);
    let mut rewards = vec![0.0f64; cap];
    // SAFETY: `plan` is live; `rewards` has `cap` writable doubles.
    ok(unsafe { vp4d_plan_get_view_rewards(plan, rewards.as_mut_ptr(), cap, &mut len) }, "vp4d_plan_get_view_rewards");

    let mut need = 0usize;
    // SAFETY: `plan` is live; a NULL buffer of capacity 0 asks for the length.
    let asked = unsafe { vp4d_plan_to_json(plan, null_mut(), 0, &mut need) };
    assert!(asked == VP4D_STATUS_BUFFER_TOO_SMALL, "vp4d_plan_to_json's length query: {asked}");
    let cap = (count(p.caps[2], need as u64) as usize).min(need);
    let mut json = vec![0u8; cap];
    // SAFETY: `plan` is live; `json` has `cap` writable bytes.
    if ok(unsafe { vp4d_plan_to_json(plan, json.as_mut_ptr().cast(), cap, &mut len) }, "vp4d_plan_to_json") {
        let text = CStr::from_bytes_until_nul(&json).expect("NUL-terminated").to_str().expect("UTF-8");
        vp4d::export::plan_json::parse_trajectories(text)
            .unwrap_or_else(|e| panic!("a plan's own JSON does not read back: {e}"));
        note("parse_trajectories of the plan's JSON: ok");
    }

    if let Some(sm) = &p.smooth {
        smooth(sm, world, plan);
    }
    // SAFETY: `plan` is live and freed once.
    unsafe { vp4d_plan_free(plan) };
    note("vp4d_plan_free");
}

fn smooth(sm: &SmoothIn, world: *const vp4d_world, plan: *const vp4d_plan) {
    let mut desc = padded(vp4d_smooth_desc {
        struct_size: 0,
        allow_violations: 0,
        catch_up: 0,
        reserved: 0,
        max_speed: 0.0,
        max_acceleration: 0.0,
        max_yaw_rate: 0.0,
        check_interval: 0.0,
        sample_rate: 0.0,
    });
    // SAFETY: `desc` is a writable padded struct.
    desc.value.struct_size = std::mem::size_of::<vp4d_smooth_desc>() as u32;
    assert!(ok(unsafe { vp4d_smooth_desc_init(&mut desc.value) }, "vp4d_smooth_desc_init"));
    let d = &mut desc.value;
    d.struct_size = size_of_sel::<vp4d_smooth_desc>(sm.size);
    if sm.size % 16 == 3 {
        desc.pad[0] = 1;
    }
    let d = &mut desc.value;
    d.allow_violations = u32::from(sm.allow_violations);
    d.catch_up = u32::from(sm.catch_up);
    d.max_speed = num(sm.max_speed, d.max_speed);
    d.max_acceleration = num(sm.max_acceleration, d.max_acceleration);
    d.max_yaw_rate = num(sm.max_yaw_rate, d.max_yaw_rate);
    d.check_interval = num(sm.check_interval, d.check_interval);
    d.sample_rate = num(sm.sample_rate, d.sample_rate);
    let mut out: *mut vp4d_smooth = null_mut();
    // SAFETY: `world` and `plan` are live; `desc` is NULL or a padded struct.
    if !ok(unsafe { vp4d_plan_smooth(world, plan, ptr_or_null(&desc, sm.desc_null), &mut out) }, "vp4d_plan_smooth") {
        return;
    }
    let (s, _) =
        fill3::<vp4d_smooth_info>(size_of_sel::<vp4d_smooth_info>(sm.size / 16), "vp4d_smooth_get_info", |ip| {
            // SAFETY: `out` is live; `ip` is a padded struct with struct_size set.
            unsafe { vp4d_smooth_get_info(out, ip) }
        });
    ok(s, "vp4d_smooth_get_info");
    let mut len = 0usize;
    // SAFETY: `out` is live; a NULL buffer of capacity 0 asks for the count.
    let asked = unsafe { vp4d_smooth_get_samples(out, u32::from(sm.drone % 4), null_mut(), 0, &mut len) };
    ok(if asked == VP4D_STATUS_BUFFER_TOO_SMALL { VP4D_STATUS_OK } else { asked }, "vp4d_smooth_get_samples (length)");
    let cap = (count(sm.caps[0], len as u64) as usize).min(len).min(4096);
    let mut samples = vec![vp4d_sample::default(); cap];
    // SAFETY: `out` is live; `samples` has `cap` writable samples.
    ok(
        unsafe { vp4d_smooth_get_samples(out, u32::from(sm.drone % 4), samples.as_mut_ptr(), cap, &mut len) },
        "vp4d_smooth_get_samples",
    );
    let cap = (count(sm.caps[1], 16) as usize).min(64);
    let mut knots = vec![0.0f64; cap];
    // SAFETY: `out` is live; `knots` has `cap` writable doubles.
    ok(unsafe { vp4d_smooth_get_knot_times(out, knots.as_mut_ptr(), cap, &mut len) }, "vp4d_smooth_get_knot_times");
    let index = count(sm.violation, 0);
    let (s, _) =
        fill3::<vp4d_violation>(size_of_sel::<vp4d_violation>(sm.drone / 16), "vp4d_smooth_get_violation", |vp| {
            // SAFETY: `out` is live; `vp` is a padded struct with struct_size set.
            unsafe { vp4d_smooth_get_violation(out, index, vp) }
        });
    ok(s, "vp4d_smooth_get_violation");
    // SAFETY: `out` is live and freed once.
    unsafe { vp4d_smooth_free(out) };
}

fn evaluate(e: &EvaluateIn, world: *const vp4d_world, shape: &Shape) {
    let (drones, steps) = (shape.starts.len(), shape.horizon);
    let count_poses = drones * steps + usize::from(e.count_off);
    let poses: Vec<vp4d_pose> = (0..count_poses)
        .map(|k| match e.poses.get(k) {
            Some([x, y, z, yaw]) => vp4d_pose { x: x.0, y: y.0, z: z.0, yaw: yaw.0 },
            None => shape.starts.get(k / steps.max(1)).copied().unwrap_or_default(),
        })
        .collect();
    let rcap = match e.rewards % 4 {
        0 => None,
        1 => Some(steps.saturating_sub(1)),
        _ => Some(steps),
    };
    let mut rewards = vec![0.0f64; rcap.unwrap_or(0)];
    let rp = if rcap.is_some() { rewards.as_mut_ptr() } else { null_mut() };
    let asked = match e.summary_size % 16 {
        0 => VP4D_PLAN_SUMMARY_SIZE_V1,
        sel => size_of_sel::<vp4d_plan_summary>(sel),
    };
    let (s, mut summary) = fill3::<vp4d_plan_summary>(asked, "vp4d_evaluate", |sp| {
        // SAFETY: `world` is live; `poses` holds `count_poses`; `rp` is NULL
        // or `rewards.len()` writable doubles; `sp` is a padded struct.
        unsafe { vp4d_evaluate(world, poses.as_ptr(), count_poses, rp, rewards.len(), sp) }
    });
    ok(s, "vp4d_evaluate");
    summary.value.struct_size = std::mem::size_of::<vp4d_plan_summary>() as u32;

    let mut descs = Vec::new();
    let mut keep: Vec<(Vec<vp4d_pose>, Option<Vec<f64>>)> = Vec::new();
    for t in e.trajectories.iter().take(3) {
        let len = (count(t.len, steps as u64) as usize).min(16);
        let d = shape.starts.get(usize::from(t.drone) % drones.max(1)).copied().unwrap_or_default();
        let poses: Vec<vp4d_pose> = (0..len)
            .map(|k| t.poses.get(k).map_or(d, |[x, y, z, yaw]| vp4d_pose { x: x.0, y: y.0, z: z.0, yaw: yaw.0 }))
            .collect();
        let pitch = t.pitch.as_ref().map(|p| (0..len).map(|k| p.get(k).map_or(0.5, |n| n.0)).collect::<Vec<f64>>());
        keep.push((poses, pitch));
    }
    for (t, (poses, pitch)) in e.trajectories.iter().zip(&keep) {
        // Without world drones a trajectory without a camera is filmed with
        // the formation's (4000 x 3000): one is given instead, to stay fast.
        let camera = t.camera.or_else(|| drones.eq(&0).then_some((Count(48), Count(36), Num(40.0), None)));
        let (w, h, focal, pp) = camera.map_or((0, 0, 0.0, None), |(w, h, f, pp)| (w.u32(), h.u32(), f.0, pp));
        descs.push(vp4d_trajectory_desc {
            struct_size: size_of_sel::<vp4d_trajectory_desc>(t.size)
                .min(std::mem::size_of::<vp4d_trajectory_desc>() as u32),
            drone: u32::from(t.drone % 4),
            has_safety_radius: u32::from(t.has_safety),
            reserved: 0,
            camera: vp4d_camera {
                width: w.min(64),
                height: h.min(64),
                focal_px: focal,
                cx: pp.map_or(0.0, |p| p.0.0),
                cy: pp.map_or(0.0, |p| p.1.0),
            },
            safety_radius: num(t.safety, 0.0),
            poses: poses.as_ptr(),
            poses_len: poses.len(),
            pitch: pitch.as_ref().map_or(null(), |p| p.as_ptr()),
        });
    }
    // SAFETY: `world` is live; `descs` holds its length of descriptors (an
    // array: struct_size never exceeds the struct), each pointing at `keep`;
    // `rp` is NULL or `rewards.len()` doubles; `summary` is padded.
    let s = unsafe {
        vp4d_evaluate_trajectories(world, descs.as_ptr(), descs.len(), rp, rewards.len(), &mut summary.value)
    };
    ok(s, "vp4d_evaluate_trajectories");
}

fuzz_target!(|inp: Input| {
    vp4d_fuzz::init();
    let mut shape = Shape {
        nx: 0,
        ny: 0,
        cell: 1.0,
        origin: (0.0, 0.0),
        horizon: 0,
        pixels: Vec::new(),
        reach: Vec::new(),
        starts: Vec::new(),
    };
    let Some(world) = build(&inp, &mut shape) else { return };
    let mut info = vp4d_world_info { struct_size: std::mem::size_of::<vp4d_world_info>() as u32, ..Default::default() };
    // SAFETY: `world` is live; `info` is a local with struct_size set.
    assert!(ok(unsafe { vp4d_world_get_info(world, &mut info) }, "vp4d_world_get_info"));
    let faces = info.faces as usize;
    if let Some(c) = &inp.coverage {
        coverage(c, world, &shape, faces);
    }
    if shape.small() {
        if let Some(p) = &inp.plan {
            plan(p, world, &shape);
        }
        if let Some(e) = &inp.evaluate {
            evaluate(e, world, &shape);
        }
    }
    // SAFETY: `world` is live and freed once.
    unsafe { vp4d_world_free(world) };
});
