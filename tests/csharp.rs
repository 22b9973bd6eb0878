//! The C# binding (bindings/csharp) under Mono: `mcs` compiles the binding
//! (warnings are errors, every public item documented), its test program
//! (tests/csharp/Vp4dTests.cs) and the example (examples/csharp), and
//! `mono` runs them against the freshly built libvp4d.so.
//!
//! - The layout: every interop struct's `Marshal.SizeOf` and field offsets
//!   equal what a C compiler makes of the header, and every `[DllImport]`
//!   matches its prototype, both ways (nothing missing, nothing extra).
//! - The corpus: plans (rewards and poses, pitch included) of six planners,
//!   single and batch queries, and a smoothing equal the Rust API's, bit
//!   for bit; a world from the C# builder, a replanner tick and image
//!   groupings equal the same calls made from Rust, and simulations (offline
//!   and receding) equal `live::simulate`'s, bit for bit.
//! - The errors: a missing file, bad syntax, bad indices, NaN, a bad option,
//!   cancelling, a throwing callback, use after Dispose and the memory
//!   budget raise the right exception with vp4d's message.
//! - Coverage: every run is traced (`mono --trace=T:Vp4d.Native`), and every
//!   C entry point must have been called.
//!
//! Mono (`mcs`, `mono`) must be installed; without it the test skips, unless
//! `VP4D_REQUIRE_CSHARP=1` (CI), which makes a missing Mono a failure.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, Query};
use vp4d::plan::PlannerKind;
use vp4d::world::{DronePose, MotionModel, World};

/// The bits of a double, as the C# program prints them.
fn b(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

fn required() -> bool {
    std::env::var("VP4D_REQUIRE_CSHARP").is_ok_and(|v| v == "1")
}

fn have(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok_and(|o| o.status.success())
}

/// The compiled binding, test program and example.
struct Built {
    dir: tempfile::TempDir,
    tests: PathBuf,
    example: PathBuf,
}

fn mcs(args: &[&str], what: &str) {
    let out = Command::new("mcs").args(["-langversion:7", "-warnaserror+"]).args(args).output().expect("mcs runs");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "mcs failed on {what}:\n{text}");
    assert!(!text.contains("warning"), "mcs warned on {what}:\n{text}");
}

/// Compiles everything with warnings as errors; the binding also with
/// `-doc`, so that a public item without a doc comment (CS1591) fails.
fn build() -> Built {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let dll = dir.path().join("Vp4d.dll");
    let mut sources: Vec<String> = std::fs::read_dir(root.join("bindings/csharp/src"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "cs"))
        .map(|p| p.display().to_string())
        .collect();
    sources.sort();
    assert!(sources.len() >= 8, "the binding's sources: {sources:?}");
    let (out, doc) = (format!("-out:{}", dll.display()), format!("-doc:{}", dir.path().join("Vp4d.xml").display()));
    let mut args = vec!["-target:library", out.as_str(), doc.as_str()];
    args.extend(sources.iter().map(String::as_str));
    mcs(&args, "the binding");
    let reference = format!("-r:{}", dll.display());
    let tests = dir.path().join("Vp4dTests.exe");
    let src = root.join("tests/csharp/Vp4dTests.cs");
    mcs(&[&reference, &format!("-out:{}", tests.display()), src.to_str().unwrap()], "the test program");
    let example = dir.path().join("PlanSplit.exe");
    let src = root.join("examples/csharp/PlanSplit.cs");
    mcs(&[&reference, &format!("-out:{}", example.display()), src.to_str().unwrap()], "the example");
    Built { dir, tests, example }
}

/// One traced run: the program's own output, and the C entry points it
/// called with the statuses they returned.
struct Run {
    stdout: String,
    calls: BTreeMap<String, BTreeMap<String, usize>>,
}

/// Runs `exe` under Mono with every P/Invoke call traced; the run must
/// print `success` and exit 0.
fn mono(exe: &Path, args: &[&str], success: &str) -> Run {
    let libs = common::lib_dir();
    let out = Command::new("mono")
        .arg("--debug")
        .arg("--trace=T:Vp4d.Native")
        .arg(exe)
        .args(args)
        // cargo's LD_LIBRARY_PATH may list an older uplifted libvp4d.so first.
        .env("LD_LIBRARY_PATH", &libs)
        .env("VP4D_GPU", "off")
        // Mono cannot map the C locale to a culture and traces the exception
        // it throws about it; a named locale avoids that noise.
        .env("LANG", "en_US.UTF-8")
        .env_remove("LC_ALL")
        .output()
        .expect("mono runs");
    let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let mut calls: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut stdout = String::new();
    for line in all.lines() {
        // "[0x..: 0.00010 0] LEAVE: (wrapper managed-to-native) Vp4d.Native:vp4d_world_load (...)result=0"
        if let Some(rest) = line.split("Vp4d.Native:").nth(1).filter(|_| line.contains("managed-to-native")) {
            if line.contains("LEAVE:") {
                let name = rest.split([' ', '(']).next().unwrap().to_string();
                let result = rest.rsplit("result=").next().filter(|_| rest.contains("result=")).unwrap_or("void");
                *calls.entry(name).or_default().entry(result.trim().to_string()).or_default() += 1;
            }
        } else if !line.starts_with('[') {
            stdout += line;
            stdout.push('\n');
        }
    }
    assert!(
        out.status.success() && stdout.lines().any(|l| l == success),
        "{} {args:?} failed ({}):\n{}",
        exe.display(),
        out.status,
        stdout
    );
    assert!(!stdout.contains("FAIL"), "{stdout}");
    Run { stdout, calls }
}

/// The lines of `text` whose first word is one of `kinds`.
fn lines(text: &str, kinds: &[&str]) -> Vec<String> {
    text.lines().filter(|l| kinds.contains(&l.split(' ').next().unwrap_or(""))).map(str::to_string).collect()
}

/// Asserts two line lists equal, naming the first difference.
fn assert_lines(what: &str, cs: &[String], rust: &[String]) {
    if let Some(i) = (0..cs.len().max(rust.len())).find(|&i| cs.get(i) != rust.get(i)) {
        panic!(
            "{what}: C# and Rust differ at line {i} (C# {} lines, Rust {}):\n  C#:   {}\n  Rust: {}",
            cs.len(),
            rust.len(),
            cs.get(i).map_or("(none)", String::as_str),
            rust.get(i).map_or("(none)", String::as_str)
        );
    }
    assert!(!cs.is_empty(), "{what}: no lines to compare");
}

// ---------------------------------------------------------------- layout

/// A struct field of the header: name, array length (0: not an array).
type Field = (String, usize);

/// A typedef struct of the header: its name and fields.
type Struct = (String, Vec<Field>);

/// The header's typedef structs.
fn header_structs(header: &str) -> Vec<Struct> {
    let mut out = Vec::new();
    let mut rest = header;
    while let Some(i) = rest.find("typedef struct {") {
        let body_end = rest[i..].find("\n}").unwrap() + i;
        let name_end = rest[body_end..].find(';').unwrap() + body_end;
        let name = rest[body_end + 2..name_end].trim().to_string();
        let body = strip_comments(&rest[i + "typedef struct {".len()..body_end]);
        let fields = body
            .split(';')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .map(|f| {
                let (_, decl) = f.rsplit_once([' ', '*']).unwrap();
                match decl.split_once('[') {
                    Some((n, len)) => (n.to_string(), len.trim_end_matches(']').parse().unwrap()),
                    None => (decl.to_string(), 0),
                }
            })
            .collect();
        out.push((name, fields));
        rest = &rest[name_end..];
    }
    out
}

fn strip_comments(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find("/*") {
        out += &rest[..i];
        rest = &rest[rest[i..].find("*/").unwrap() + i + 2..];
    }
    out + rest
}

/// The header's prototypes: name, return type, parameter types.
fn header_functions(header: &str) -> Vec<(String, String, Vec<String>)> {
    let code = strip_comments(header);
    code.lines()
        .filter(|l| l.ends_with(");") && l.contains("vp4d_") && !l.starts_with("typedef") && !l.starts_with(' '))
        .map(|l| {
            let (head, params) = l.trim_end_matches(");").split_once('(').unwrap();
            let (ret, name) = head.rsplit_once([' ', '*']).unwrap();
            let ret = format!("{}{}", ret.trim(), if head.contains('*') { "*" } else { "" });
            let params = if params == "void" {
                vec![]
            } else {
                params
                    .split(", ")
                    .map(|p| {
                        let (ty, _) = p.rsplit_once([' ', '*']).unwrap();
                        let stars = p.matches('*').count();
                        format!("{}{}", ty.trim_end_matches('*').trim(), "*".repeat(stars))
                    })
                    .collect()
            };
            (name.to_string(), ret, params)
        })
        .collect()
}

/// The C# type a C parameter must be declared as (P/Invoke's view:
/// `T&` is `ref`/`out`, `T[]` an array, handles their SafeHandle class).
fn csharp_types(c: &str, function: &str) -> Vec<String> {
    const HANDLES: [(&str, &str); 9] = [
        ("vp4d_world", "WorldHandle"),
        ("vp4d_world_builder", "WorldBuilderHandle"),
        ("vp4d_coverage", "CoverageHandle"),
        ("vp4d_plan", "PlanHandle"),
        ("vp4d_replanner", "ReplannerHandle"),
        ("vp4d_simulation", "SimulationHandle"),
        ("vp4d_smooth", "SmoothHandle"),
        ("vp4d_image_model", "ImageModelHandle"),
        ("vp4d_grouping", "GroupingHandle"),
    ];
    let base = c.trim_start_matches("const ").trim_end_matches('*');
    let stars = c.matches('*').count();
    if let Some((_, h)) = HANDLES.iter().find(|(n, _)| *n == base) {
        // A _free takes the raw pointer (SafeHandle.ReleaseHandle passes it).
        return match stars {
            1 if function.ends_with("_free") => vec!["IntPtr".into()],
            1 => vec![h.to_string()],
            _ => vec![format!("{h}&")],
        };
    }
    let scalar = match base {
        "uint32_t" => "UInt32",
        "uint64_t" => "UInt64",
        "int32_t" | "vp4d_status" => "Int32",
        "double" => "Double",
        "size_t" => "UIntPtr",
        "char" | "uint8_t" => "Byte",
        "void" => "IntPtr",
        other => other,
    };
    match stars {
        0 => vec![scalar.into()],
        // A pointer is an array, or `ref`/`out` of one value.
        1 if base == "void" => vec!["IntPtr".into()],
        1 => vec![format!("{scalar}[]"), format!("{scalar}&")],
        _ => vec![format!("{scalar}&")],
    }
}

/// A C program printing every struct's size and every field's offset.
fn c_layout_program(structs: &[Struct]) -> String {
    let mut c = String::from("#include <stdio.h>\n#include <stddef.h>\n#include \"vp4d.h\"\nint main(void) {\n");
    for (name, fields) in structs {
        writeln!(c, "  printf(\"size {name} %zu\\n\", sizeof({name}));").unwrap();
        for (f, n) in fields {
            if *n == 0 {
                writeln!(c, "  printf(\"offset {name} {f} %zu\\n\", offsetof({name}, {f}));").unwrap();
            } else {
                // An array field is declared element by element in C#.
                for k in 0..*n {
                    writeln!(c, "  printf(\"offset {name} {f}{k} %zu\\n\", offsetof({name}, {f}) + {k} * sizeof(((({name}*)0)->{f})[0]));")
                        .unwrap();
                }
            }
        }
    }
    c + "  return 0;\n}\n"
}

fn check_layout(built: &Built, calls: &mut BTreeMap<String, BTreeMap<String, usize>>) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(root.join("include/vp4d.h")).unwrap();
    let structs = header_structs(&header);
    assert!(structs.len() >= 20, "the header's structs: {:?}", structs.iter().map(|s| &s.0).collect::<Vec<_>>());
    let src = built.dir.path().join("layout.c");
    std::fs::write(&src, c_layout_program(&structs)).unwrap();
    let exe = built.dir.path().join("layout");
    common::cc::compile(src.to_str().unwrap(), &exe, &[]);
    let c_out = String::from_utf8(Command::new(&exe).output().unwrap().stdout).unwrap();
    let run = mono(&built.tests, &["layout"], "layout passed");
    merge(calls, &run.calls);
    let set = |t: &str, kinds: &[&str]| lines(t, kinds).into_iter().collect::<BTreeSet<String>>();
    let (cs, c) = (set(&run.stdout, &["size", "offset"]), set(&c_out, &["size", "offset"]));
    let only_c: Vec<_> = c.difference(&cs).collect();
    let only_cs: Vec<_> = cs.difference(&c).collect();
    assert!(
        only_c.is_empty() && only_cs.is_empty(),
        "struct layouts differ:\n  C only:  {only_c:?}\n  C# only: {only_cs:?}"
    );
    // The declarations against the prototypes, both ways.
    let functions = header_functions(&header);
    assert!(functions.len() >= 60, "the header's functions: {}", functions.len());
    let imports: BTreeMap<String, String> = lines(&run.stdout, &["import"])
        .into_iter()
        .map(|l| {
            let w: Vec<&str> = l.splitn(5, ' ').collect();
            assert_eq!((w[1], w[2]), ("vp4d", "Cdecl"), "{l}: every import is from vp4d, cdecl");
            (w[3].to_string(), w[4].to_string())
        })
        .collect();
    for (name, ret, params) in &functions {
        let got = imports.get(name).unwrap_or_else(|| panic!("{name} has no [DllImport] in the C# binding"));
        let (got_ret, got_params) = got.split_once(' ').unwrap();
        let want_ret = match ret.as_str() {
            "void" => "Void".to_string(),
            "const char*" => "IntPtr".to_string(),
            r => csharp_types(r, name)[0].clone(),
        };
        assert_eq!(got_ret, want_ret, "{name}: return type");
        let got_params: Vec<&str> = got_params.trim_matches(['(', ')']).split(", ").filter(|p| !p.is_empty()).collect();
        assert_eq!(got_params.len(), params.len(), "{name}: {got_params:?} for C {params:?}");
        for (k, (g, c)) in got_params.iter().zip(params).enumerate() {
            let ok = csharp_types(c, name);
            assert!(ok.iter().any(|o| o == g), "{name} parameter {k}: C {c} declared as {g}, expected one of {ok:?}");
        }
    }
    let extra: Vec<_> = imports.keys().filter(|k| !functions.iter().any(|f| &f.0 == *k)).collect();
    assert!(extra.is_empty(), "C# declares functions the header lacks: {extra:?}");
    assert!(
        run.stdout.contains("callback vp4d_progress_fn Cdecl Int32 (IntPtr, Double)"),
        "the progress callback's delegate: {}",
        run.stdout
    );
    let abi = format!("abi {} {}", vp4d::ffi::VP4D_ABI_VERSION, env!("CARGO_PKG_VERSION"));
    assert!(run.stdout.contains(&abi), "no '{abi}' in:\n{}", run.stdout);
    assert!(run.stdout.contains("unity frame checked"), "{}", run.stdout);
    // The table for the README and the issue note.
    let mut table = String::from(
        "| C struct | C sizeof | C# Marshal.SizeOf | fields (offsets equal) |\n| --- | --- | --- | --- |\n",
    );
    let size_in = |text: &str, name: &str| {
        let line = lines(text, &["size"]).into_iter().find(|l| l.split(' ').nth(1) == Some(name)).unwrap();
        line.rsplit(' ').next().unwrap().to_string()
    };
    for (name, fields) in &structs {
        let fields = fields.iter().map(|f| f.1.max(1)).sum::<usize>();
        writeln!(table, "| `{name}` | {} | {} | {fields} |", size_in(&c_out, name), size_in(&run.stdout, name))
            .unwrap();
    }
    table
}

fn merge(into: &mut BTreeMap<String, BTreeMap<String, usize>>, from: &BTreeMap<String, BTreeMap<String, usize>>) {
    for (name, results) in from {
        for (r, n) in results {
            *into.entry(name.clone()).or_default().entry(r.clone()).or_default() += n;
        }
    }
}

// ---------------------------------------------------------------- corpus

const PLANNERS: [(&str, PlannerKind); 6] = [
    ("Sequential", PlannerKind::Sequential),
    ("SequentialUnconstrained", PlannerKind::SequentialUnconstrained),
    ("Formation", PlannerKind::Formation),
    ("Coordinated", PlannerKind::Coordinated),
    ("ViewSearch", PlannerKind::ViewSearch),
    ("Myopic", PlannerKind::Myopic),
];

fn cpu() -> CoverageOptions {
    let mut o = CoverageOptions { render_scale: None, threads: Some(0), ..Default::default() };
    o.backend = Backend::Cpu;
    o
}

fn rust_plan(s: &vp4d::Scenario, kind: PlannerKind) -> vp4d::plan::Plan {
    let mut settings = vp4d::setup::plan_settings_with(s, kind);
    settings.coverage.threads = Some(0);
    settings.coverage.backend = Backend::Cpu;
    vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap()
}

/// The corpus mode's smoothing lines of `p` (within 5 m/s, 4 m/s^2, 3 rad/s).
fn rust_smooth_lines(w: &World, p: &vp4d::plan::Plan, out: &mut String) {
    use vp4d::flight::smooth::{DEFAULT_SAMPLE_RATE, LimitOverrides, SmoothSettings, smooth};
    let settings = SmoothSettings {
        limits: LimitOverrides { max_speed: Some(5.0), max_acceleration: Some(4.0), max_yaw_rate: Some(3.0) },
        ..Default::default()
    };
    let sm = smooth(w, &p.trajectories, &settings).unwrap();
    writeln!(out, "smooth {} {} {}", sm.trajectories.len(), b(sm.duration()), u8::from(sm.is_clear())).unwrap();
    for (k, t) in sm.knot_times.iter().enumerate() {
        writeln!(out, "knot {k} {}", b(*t)).unwrap();
    }
    for (d, tr) in sm.trajectories.iter().enumerate() {
        let s = tr.samples(DEFAULT_SAMPLE_RATE).unwrap();
        let mid = &s[s.len() / 2];
        writeln!(out, "samples {d} {} {} {} {}", s.len(), b(mid.x), b(mid.pitch), b(s[s.len() - 1].t)).unwrap();
    }
    use vp4d::export::altitude::AltitudeReference;
    use vp4d::export::{ExportFormat, ExportRequest, export_files};
    let geo = Some(vp4d::world::GeoOrigin { latitude: 47.3769, longitude: 8.5417, altitude: 408.0, heading: 30.0 });
    let base = ExportRequest::new;
    // The C# side's ExportFormat numbers (VP4D_EXPORT_*).
    let requests = [
        (
            1,
            ExportRequest {
                geo,
                altitude: Some(AltitudeReference::Ground),
                rate: Some(7.5),
                ..base(ExportFormat::Csv)
            },
        ),
        (8, ExportRequest { geo, drone: Some(0), ..base(ExportFormat::Wpml) }),
        (5, ExportRequest { with_scene: true, ..base(ExportFormat::Usd) }),
        (6, ExportRequest { with_scene: true, binary: true, ..base(ExportFormat::Gltf) }),
        (7, ExportRequest { geo, drone: Some(0), ..base(ExportFormat::Litchi) }),
        (
            3,
            ExportRequest {
                geo,
                drone: Some(1),
                altitude: Some(AltitudeReference::Ellipsoid),
                ..base(ExportFormat::QgcPlan)
            },
        ),
    ];
    for (code, req) in &requests {
        let files = export_files(w, &sm, req).unwrap();
        let bytes = &files[0].bytes;
        let fnv =
            bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &x| (h ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3));
        writeln!(out, "export {code} {} {fnv:016x}", bytes.len()).unwrap();
    }
}

/// What the corpus mode prints, computed with the Rust API.
fn rust_corpus(scenario: &Path, planners: &[(&str, PlannerKind)]) -> String {
    let s = vp4d::Scenario::load(scenario).unwrap();
    let w = &s.world;
    let engine = CoverageEngine::new(w, cpu()).unwrap();
    let faces = engine.layout().areas.len();
    let mut out = format!("info {} {} {} {faces}\n", w.drones().len(), w.actors().len(), w.time().horizon);
    for (d, drone) in w.drones().iter().enumerate() {
        let c = &drone.camera;
        let values = [
            c.focal_px,
            c.principal_point.x,
            c.principal_point.y,
            c.tilt,
            drone.limits.max_speed,
            drone.limits.max_yaw_rate,
            drone.limits.max_acceleration,
            drone.safety_radius,
            drone.start.x,
            drone.start.y,
            drone.start.z,
            drone.start.yaw,
            drone.limits.max_yaw_acceleration,
        ];
        writeln!(out, "drone {d} {} {} {}", c.width, c.height, values.map(b).join(" ")).unwrap();
    }
    let mut first: Option<Vec<Vec<DronePose>>> = None;
    for (name, kind) in planners {
        let p = rust_plan(&s, *kind);
        let mean = p.evaluation.mean_view_reward;
        writeln!(out, "plan {name} {} {} {}", p.trajectories.len(), p.evaluation.view_reward_per_step.len(), b(mean))
            .unwrap();
        for (t, r) in p.evaluation.view_reward_per_step.iter().enumerate() {
            writeln!(out, "reward {name} {t} {}", b(*r)).unwrap();
        }
        for (d, tr) in p.trajectories.iter().enumerate() {
            for (t, q) in tr.poses.iter().enumerate() {
                let pose = [q.x, q.y, q.z, q.yaw, tr.pitch_at(t)].map(b).join(" ");
                writeln!(out, "pose {name} {d} {t} {pose}").unwrap();
            }
        }
        if *kind != PlannerKind::Formation {
            // Scoring a plan's own trajectories gives its reward, with the
            // world's cameras or each pose's pitch.
            writeln!(out, "evaluate {name} {} {}", b(mean), b(mean)).unwrap();
        }
        if first.is_none() {
            first = Some(p.trajectories.iter().map(|t| t.poses.clone()).collect());
            rust_smooth_lines(w, &p, &mut out);
        }
    }
    let starts_csv = scenario.with_file_name("starts.csv");
    if starts_csv.is_file() {
        let n = vp4d::scenario::gp::start_configurations(&starts_csv, w.drones().len()).unwrap().len();
        let moved = s.with_gp_starts(&starts_csv, n - 1).unwrap();
        let mut settings = vp4d::setup::plan_settings_with(&moved, PlannerKind::Sequential);
        settings.coverage.threads = Some(0);
        settings.coverage.backend = Backend::Cpu;
        settings.coverage.render_scale = Some(0.05);
        let p = vp4d::plan::run(&moved.world, &settings, &mut |_| true).unwrap().unwrap();
        let start = moved.world.drones()[0].start;
        writeln!(out, "starts {n} {} {} {}", b(start.x), b(start.yaw), b(p.evaluation.mean_view_reward)).unwrap();
    }
    for (code, motion) in [(1, MotionModel::Dynamic), (2, MotionModel::Limits), (3, MotionModel::OneCell)] {
        let moved = vp4d::Scenario { world: w.with_motion(motion), ..s.clone() };
        let p = rust_plan(&moved, PlannerKind::ViewSearch);
        writeln!(out, "motion {code} {} {}", p.evaluation.view_reward_per_step.len(), b(p.evaluation.mean_view_reward))
            .unwrap();
    }
    let first = first.unwrap();
    for (d, drone) in w.drones().iter().enumerate() {
        for t in (0..w.time().horizon).step_by(4) {
            let img = engine.query(&drone.camera, &first[d][t], t).unwrap();
            let seen: Vec<_> = img.faces().filter(|f| f.pixels > 0.0).collect();
            writeln!(out, "query {d} {t} {}", seen.len()).unwrap();
            for f in seen {
                writeln!(out, "face {d} {t} {} {} {} {}", f.actor, f.face, b(f.pixels), b(f.ppa)).unwrap();
            }
        }
    }
    let queries: Vec<Query> =
        first[0].iter().enumerate().map(|(t, q)| Query { camera: w.drones()[0].camera, pose: *q, t }).collect();
    for (i, img) in engine.query_many(&queries).unwrap().iter().enumerate() {
        for g in (0..faces).filter(|&g| img.pixels(g) != 0.0) {
            writeln!(out, "batch {i} {g} {}", b(img.pixels(g))).unwrap();
        }
    }
    out
}

const CORPUS_KINDS: [&str; 14] = [
    "info", "drone", "plan", "reward", "pose", "evaluate", "query", "face", "batch", "smooth", "knot", "samples",
    "export", "starts",
];

fn check_corpus(built: &Built, calls: &mut BTreeMap<String, BTreeMap<String, usize>>, times: &mut Vec<String>) {
    let corpus = common::corpus_dir();
    let cases: [(&str, &[(&str, PlannerKind)]); 2] =
        [("split/seq.yaml", &PLANNERS[..]), ("corridor/seq.yaml", &PLANNERS[..1])];
    for (file, planners) in cases {
        let scenario = corpus.join(file);
        let names: Vec<&str> = planners.iter().map(|p| p.0).collect();
        let mut args = vec!["corpus", scenario.to_str().unwrap()];
        args.extend(&names);
        let t0 = Instant::now();
        let run = mono(&built.tests, &args, "corpus passed");
        times.push(format!("corpus {file}: {:.1} s", t0.elapsed().as_secs_f64()));
        merge(calls, &run.calls);
        let rust = rust_corpus(&scenario, planners);
        assert_lines(&format!("{file} ({names:?})"), &lines(&run.stdout, &CORPUS_KINDS), &lines(&rust, &CORPUS_KINDS));
    }
}

// ---------------------------------------------------------------- builder

/// The C# builder's world, made by the same C calls from Rust.
fn rust_builder_world() -> (u32, f64) {
    use vp4d::ffi::*;
    let (nx, ny, horizon) = (20usize, 12usize, 6u32);
    let mut heights = vec![0.0; nx * ny];
    for i in 8..10 {
        for j in 0..4 {
            heights[i * ny + j] = 3.0;
        }
    }
    // SAFETY: every pointer below is to live, initialised Rust data of the
    // length passed beside it, and each handle is used only between its
    // constructor and its _free (the header's pointer rules).
    unsafe {
        let mut desc = common::abi::desc_init(vp4d_world_builder_desc_init);
        (desc.map_nx, desc.map_ny, desc.steps, desc.heights) = (nx as u32, ny as u32, horizon, heights.as_ptr());
        let mut bld = std::ptr::null_mut();
        assert_eq!(vp4d_world_builder_new(&desc, &mut bld), 0);
        // Length 1 m, the C# ActorDesc default (the rest as the C# test sets it).
        let actor = |shape, sides, width, radius, height, poses: &[vp4d_pose2], name: *const std::ffi::c_char| {
            let mut a = common::abi::desc_init(vp4d_actor_desc_init);
            (a.shape, a.sides, a.length, a.width, a.radius, a.height) = (shape, sides, 1.0, width, radius, height);
            (a.poses, a.steps, a.name) = (poses.as_ptr(), poses.len(), name);
            a
        };
        let walk: Vec<vp4d_pose2> = (0..6).map(|t| vp4d_pose2 { x: 4.0 + 0.5 * t as f64, y: 6.0, yaw: 0.0 }).collect();
        let box_actor = actor(VP4D_SHAPE_BOX, 8, 0.6, 0.5, 1.8, &walk, c"walker".as_ptr());
        assert_eq!(vp4d_world_builder_add_actor(bld, &box_actor), 0);
        let walk2: Vec<vp4d_pose2> =
            (0..6).map(|t| vp4d_pose2 { x: 14.0, y: 3.0 + 0.5 * t as f64, yaw: std::f64::consts::FRAC_PI_2 }).collect();
        let cylinder = actor(VP4D_SHAPE_CYLINDER, 6, 1.0, 0.4, 1.7, &walk2, std::ptr::null());
        assert_eq!(vp4d_world_builder_add_actor(bld, &cylinder), 0);
        let vertices = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let indices = [0u32, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let face_ids = [0u32, 0, 1, 1];
        let poses: Vec<vp4d_pose2> = (0..6).map(|t| vp4d_pose2 { x: 10.0, y: 9.0, yaw: 0.1 * t as f64 }).collect();
        let name = c"tetra";
        let mut m = common::abi::desc_init(vp4d_mesh_actor_desc_init);
        m.vertices = vertices.as_ptr();
        m.vertex_count = 4;
        m.indices = indices.as_ptr();
        m.triangle_count = 4;
        m.face_ids = face_ids.as_ptr();
        m.poses = poses.as_ptr();
        m.steps = 6;
        m.name = name.as_ptr();
        assert_eq!(vp4d_world_builder_add_mesh_actor(bld, &m), 0);
        let wall = [16.0, 8.0, 0.0, 18.0, 8.0, 0.0, 18.0, 8.0, 4.0, 16.0, 8.0, 4.0];
        let tris = [0u32, 1, 2, 0, 2, 3];
        assert_eq!(vp4d_world_builder_add_mesh(bld, c"wall".as_ptr(), wall.as_ptr(), 4, tris.as_ptr(), 2), 0);
        // The C# DroneDesc's defaults: tilt 1.2, the rest vp4d_drone_desc_init's.
        let drone = |x: f64, y: f64, pp: bool| {
            let mut d = common::abi::desc_init(vp4d_drone_desc_init);
            d.start = vp4d_pose { x, y, z: 4.0, yaw: 0.0 };
            let (cx, cy) = if pp { (80.0, 60.0) } else { (0.0, 0.0) };
            d.camera = vp4d_camera { width: 160, height: 120, focal_px: 120.0, cx, cy };
            d.tilt = 1.2;
            d
        };
        assert_eq!(vp4d_world_builder_add_drone(bld, &drone(2.0, 2.0, false)), 0);
        assert_eq!(vp4d_world_builder_add_drone(bld, &drone(2.0, 10.0, true)), 0);
        let mut world = std::ptr::null_mut();
        assert_eq!(vp4d_world_builder_build(bld, &mut world), 0);
        vp4d_world_builder_free(bld);
        let mut info = std::mem::zeroed::<vp4d_world_info>();
        info.struct_size = std::mem::size_of::<vp4d_world_info>() as u32;
        assert_eq!(vp4d_world_get_info(world, &mut info), 0);
        let mut desc = common::abi::desc_init(vp4d_plan_desc_init);
        desc.planner = VP4D_PLANNER_SEQUENTIAL;
        desc.backend = VP4D_BACKEND_CPU;
        let mut plan = std::ptr::null_mut();
        assert_eq!(vp4d_plan_run(world, &desc, &mut plan), 0);
        let mut s = std::mem::zeroed::<vp4d_plan_summary>();
        s.struct_size = std::mem::size_of::<vp4d_plan_summary>() as u32;
        assert_eq!(vp4d_plan_get_summary(plan, &mut s), 0);
        vp4d_plan_free(plan);
        vp4d_world_free(world);
        (info.faces, s.mean_view_reward)
    }
}

// ------------------------------------------------------------- replanner

/// The replanner mode's tick, with the Rust API: drones where the
/// sequential plan starts them, actors observed at t = 0.
fn rust_replan(scenario: &Path, actors_file: &Path) -> String {
    use vp4d::live::replanner::{ActorInput, Observation, OnlineSettings, Replanner};
    let s = vp4d::Scenario::load(scenario).unwrap();
    let w = &s.world;
    let mut text = String::new();
    for (a, actor) in w.actors().iter().enumerate() {
        for t in 0..2 {
            let q = actor.trajectory()[t];
            writeln!(text, "{a} {t} {} {} {}", b(q.x), b(q.y), b(q.yaw)).unwrap();
        }
    }
    std::fs::write(actors_file, text).unwrap();
    let mut settings = OnlineSettings::new(w);
    settings.horizon = 4;
    settings.planner = PlannerKind::Sequential;
    settings.budget = None;
    settings.coverage.threads = Some(0);
    let mut r = Replanner::new(w, settings).unwrap();
    let p = rust_plan(&s, PlannerKind::Sequential);
    let drones: Vec<DronePose> = p.trajectories.iter().map(|t| t.poses[0]).collect();
    let actors = w.actors().iter().map(|a| a.trajectory()[0]).collect();
    r.observe(Observation { time: 0.0, drones, velocities: vec![], actors: ActorInput::Observed(actors) }).unwrap();
    while !r.step(1).unwrap() {}
    let tick = r.plan().unwrap();
    let mut out = String::new();
    for (d, poses) in tick.poses.iter().enumerate() {
        let ps: Vec<String> = poses.iter().map(|q| [q.x, q.y, q.z, q.yaw].map(b).join(" ")).collect();
        writeln!(out, "replan {d} {}", ps.join(" ")).unwrap();
    }
    out
}

// -------------------------------------------------------------- simulate

/// The simulate mode's runs with the Rust API, with the settings
/// `vp4d_simulate` makes of the C# options: the view search on the CPU on
/// the calling thread at render scale 0.1 (a plan desc's 0), the actors
/// 0.5 m off their script (seed 7); offline, then receding with a 4-step
/// horizon, no tick budget and the oracle predictor; then offline with no
/// plan desc (the simulator's planner).
fn rust_simulate(scenario: &Path) -> String {
    use vp4d::live::simulate::{Mode, Predictor, SimulationSettings, simulate};
    let s = vp4d::Scenario::load(scenario).unwrap();
    let w = &s.world;
    let settings = |mode, plan: Option<Backend>| {
        let mut st = SimulationSettings::new(w, mode);
        st.plan = vp4d::setup::plan_settings_with(&s, PlannerKind::ViewSearch);
        if let Some(backend) = plan {
            st.plan.coverage.threads = Some(0);
            st.plan.coverage.backend = backend;
        }
        st.plan.coverage.render_scale = Some(0.1);
        st
    };
    let mut out = String::new();
    for (name, mode) in [("offline", Mode::Offline), ("receding", Mode::Receding)] {
        let mut st = settings(mode, Some(Backend::Cpu));
        (st.deviation, st.seed) = (0.5, 7);
        if mode == Mode::Receding {
            (st.horizon, st.budget, st.predictor) = (4, None, Predictor::Oracle);
        }
        let sim = simulate(w, &st, &mut |_| true).unwrap().unwrap();
        let e = &sim.realized;
        let filtered: usize = sim.ticks.iter().map(|t| t.filtered).sum();
        let fallbacks: usize =
            sim.ticks.iter().map(|t| t.sources.iter().filter(|&&k| k != vp4d::live::PlanSource::Planned).count()).sum();
        let planned = sim.planned.as_ref().map_or("none".to_string(), |p| b(p.mean_view_reward));
        writeln!(
            out,
            "simulation {name} {} {} {} {} {} {} {} {} {filtered} {fallbacks} {} {} {planned}",
            sim.trajectories.len(),
            e.view_reward_per_step.len(),
            sim.ticks.len(),
            e.collisions,
            e.conflict_events,
            sim.actor_safety_violations,
            sim.actor_safety_violations_at_steps,
            sim.drone_separation_violations,
            b(e.mean_view_reward),
            b(e.mean_view_reward_per_drone)
        )
        .unwrap();
        for (t, r) in e.view_reward_per_step.iter().enumerate() {
            writeln!(out, "simreward {name} {t} {}", b(*r)).unwrap();
        }
    }
    let sim = simulate(w, &settings(Mode::Offline, None), &mut |_| true).unwrap().unwrap();
    let planned = sim.planned.as_ref().unwrap().mean_view_reward;
    writeln!(out, "simdefault {} {}", b(sim.realized.mean_view_reward), b(planned)).unwrap();
    out
}

// --------------------------------------------------------------- cluster

/// 12 cameras on a circle of radius 10, 5 m up, each looking at a point
/// of the ground near the centre; a CSV of their centres and camera-to-
/// world rotations (COLMAP/OpenCV axes).
fn write_csv_model(path: &Path) {
    use glam::{DMat3, DQuat, DVec3};
    let mut csv = String::from("name,x,y,z,qw,qx,qy,qz\n");
    for k in 0..12 {
        let a = std::f64::consts::TAU * k as f64 / 12.0;
        let c = DVec3::new(10.0 * a.cos(), 10.0 * a.sin(), 5.0);
        let target = DVec3::new(2.0 * (3.0 * a).cos(), 2.0 * (2.0 * a).sin(), 0.0);
        let f = (target - c).normalize();
        let r = f.cross(DVec3::Z).normalize();
        let d = f.cross(r);
        let q = DQuat::from_mat3(&DMat3::from_cols(r, d, f)).normalize();
        writeln!(csv, "img{k:02},{},{},{},{},{},{},{}", c.x, c.y, c.z, q.w, q.x, q.y, q.z).unwrap();
    }
    std::fs::write(path, csv).unwrap();
}

fn rust_cluster(path: &Path) -> String {
    use vp4d::cluster::{self, ClusterSettings, Method, Target, colmap};
    let model = colmap::load_csv(path).unwrap();
    let mut out = format!("model Csv {} {} 0\n", model.images.len(), model.cameras.len());
    let ground = Some(cluster::Plane::from_coefficients(0.0, 0.0, 1.0, 0.0).unwrap());
    for (method, name, target, seed, ground) in [
        (Method::Sequence, "Sequence", Target::Size(3), 0, None),
        (Method::Grid, "Grid", Target::Clusters(4), 0, ground),
        (Method::RayGround, "RayGround", Target::Clusters(3), 7, ground),
    ] {
        let g = cluster::cluster(&model, &ClusterSettings { method, target, seed, ground }).unwrap();
        let overlap = g.quality.mean_footprint_overlap.map_or("none".to_string(), b);
        writeln!(
            out,
            "grouping {name} {} {} {} {overlap}",
            g.groups.len(),
            u8::from(g.medoids.is_some()),
            b(g.quality.mean_view_angle_deg)
        )
        .unwrap();
        let id = |i: &usize| model.images[*i].id.to_string();
        for (k, grp) in g.groups.iter().enumerate() {
            writeln!(out, "group {name} {k} {}", grp.iter().map(id).collect::<Vec<_>>().join(",")).unwrap();
        }
        let medoids = g.medoids.as_ref().map(|m| m.iter().map(id).collect::<Vec<_>>().join(",")).unwrap_or_default();
        writeln!(out, "medoids {name} {medoids}").unwrap();
    }
    out
}

// ------------------------------------------------------------------ test

#[test]
fn the_csharp_binding_matches_the_header_and_the_rust_api() {
    if !common::have_corpus() {
        return;
    }
    if !(have("mcs") && have("mono")) {
        assert!(!required(), "VP4D_REQUIRE_CSHARP=1 but mcs or mono is missing (apt install mono-mcs mono-runtime)");
        eprintln!("skipped: no Mono (apt install mono-mcs mono-runtime)");
        return;
    }
    let start = Instant::now();
    let built = build();
    let mut times = vec![format!("compile (binding, tests, example): {:.1} s", start.elapsed().as_secs_f64())];
    let mut calls = BTreeMap::new();
    let table = check_layout(&built, &mut calls);
    check_corpus(&built, &mut calls, &mut times);

    let split = common::corpus_dir().join("split/seq.yaml");
    let split = split.to_str().unwrap();
    let tmp = built.dir.path().to_str().unwrap();
    let t0 = Instant::now();
    let tiny = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/tiny.json");
    let run = mono(&built.tests, &["errors", split, tmp, tiny.to_str().unwrap()], "errors passed");
    times.push(format!("errors: {:.1} s", t0.elapsed().as_secs_f64()));
    merge(&mut calls, &run.calls);
    // Each expected failure is printed with its status and vp4d's message.
    for want in [
        "error Io ",
        "error Parse ",
        "error OutOfRange drone = 4: the world has 4 drones",
        "error InvalidArgument pose[0] = NaN",
        "error Cancelled ",
        "error TooLarge render_scale = 1: the coverage engine would need",
        "managed ObjectDisposedException Plan.Trajectory after Dispose",
        "managed InvalidTimeZoneException from the progress callback",
    ] {
        assert!(run.stdout.lines().any(|l| l.starts_with(want)), "no '{want}' in:\n{}", run.stdout);
    }
    let s = vp4d::Scenario::load(&tiny).unwrap();
    let reward = rust_plan(&s, vp4d::setup::planner_kind(&s).unwrap()).evaluation.mean_view_reward;
    assert_lines("the world from text", &lines(&run.stdout, &["fromtext"]), &[format!("fromtext {}", b(reward))]);

    let run = mono(&built.tests, &["builder"], "builder passed");
    merge(&mut calls, &run.calls);
    let (faces, reward) = rust_builder_world();
    assert_lines(
        "the builder's world",
        &lines(&run.stdout, &["built", "builtplan"]),
        &[format!("built 2 3 {faces} 2 20 12 6"), format!("builtplan {}", b(reward))],
    );

    let actors_file = built.dir.path().join("actors.txt");
    let rust = rust_replan(Path::new(split), &actors_file);
    let run = mono(&built.tests, &["replanner", split, actors_file.to_str().unwrap()], "replanner passed");
    merge(&mut calls, &run.calls);
    assert_lines("the replanner's first tick", &lines(&run.stdout, &["replan"]), &lines(&rust, &["replan"]));

    let t0 = Instant::now();
    let run = mono(&built.tests, &["simulate", split], "simulate passed");
    times.push(format!("simulate: {:.1} s", t0.elapsed().as_secs_f64()));
    merge(&mut calls, &run.calls);
    for want in [
        "error InvalidArgument desc.horizon = 1",
        "error InvalidArgument desc.deviation = NaN",
        "error InvalidArgument plan.planner",
        "error Cancelled ",
        "managed ObjectDisposedException Simulation.Info after Dispose",
    ] {
        assert!(run.stdout.lines().any(|l| l.starts_with(want)), "no '{want}' in:\n{}", run.stdout);
    }
    let kinds = ["simulation", "simreward", "simdefault"];
    assert_lines("the simulations", &lines(&run.stdout, &kinds), &lines(&rust_simulate(Path::new(split)), &kinds));

    let csv = built.dir.path().join("model.csv");
    write_csv_model(&csv);
    let run = mono(&built.tests, &["cluster", csv.to_str().unwrap()], "cluster passed");
    merge(&mut calls, &run.calls);
    let kinds = ["model", "grouping", "group", "medoids"];
    assert_lines("the groupings", &lines(&run.stdout, &kinds), &lines(&rust_cluster(&csv), &kinds));

    let run = mono(&built.tests, &["threads", split], "threads passed");
    merge(&mut calls, &run.calls);

    // The benchmark mode, one round: it runs; its figures are not judged here.
    let run = mono(&built.tests, &["bench", split, "1"], "bench passed");
    assert_eq!(lines(&run.stdout, &["bench"]).iter().filter(|l| l.ends_with(" us")).count(), 6, "{}", run.stdout);
    merge(&mut calls, &run.calls);

    let t0 = Instant::now();
    let run = mono(&built.example, &[split], "PlanSplit done");
    times.push(format!("example: {:.1} s", t0.elapsed().as_secs_f64()));
    merge(&mut calls, &run.calls);

    // Every entry point of the header was called from C#.
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/vp4d.h")).unwrap();
    let functions = header_functions(&header);
    let missed: Vec<&str> = functions.iter().map(|f| f.0.as_str()).filter(|f| !calls.contains_key(*f)).collect();
    const STATUS: [&str; 13] = [
        "OK",
        "NULL_ARGUMENT",
        "INVALID_ARGUMENT",
        "PARSE",
        "IO",
        "BUFFER_TOO_SMALL",
        "OUT_OF_RANGE",
        "INFEASIBLE",
        "UNSUPPORTED",
        "CANCELLED",
        "IN_PROGRESS",
        "PANIC",
        "TOO_LARGE",
    ];
    let mut report = String::from("| entry point | calls | returned |\n| --- | --- | --- |\n");
    for (name, ret, _) in &functions {
        let r = calls.get(name).cloned().unwrap_or_default();
        let total: usize = r.values().sum();
        let results: Vec<String> = if ret == "vp4d_status" {
            r.iter()
                .map(|(k, n)| {
                    let status = k.parse::<usize>().ok().and_then(|i| STATUS.get(i)).map_or(k.as_str(), |s| *s);
                    format!("{status} x{n}")
                })
                .collect()
        } else {
            vec![format!("({ret})")]
        };
        writeln!(report, "| `{name}` | {total} | {} |", results.join(", ")).unwrap();
    }
    times.push(format!("total: {:.1} s", start.elapsed().as_secs_f64()));
    eprintln!("{report}\n{table}\n{}", times.join("\n"));
    if let Ok(dir) = std::env::var("VP4D_CSHARP_REPORT") {
        std::fs::write(Path::new(&dir).join("csharp-report.md"), format!("{report}\n{table}\n{}\n", times.join("\n")))
            .unwrap();
    }
    assert!(missed.is_empty(), "entry points the C# tests never call: {missed:?}");
    // Failures came back as statuses, not only successes: the error paths ran.
    let failed: usize =
        calls.values().flat_map(|r| r.iter()).filter(|(k, _)| !["0", "void"].contains(&k.as_str())).count();
    assert!(failed >= 10, "few failing calls were traced: {calls:?}");
}
