//! `vp4d export`: a plan smoothed into flyable trajectories (`flight::smooth`),
//! written for drone and DCC tools (`export::samples`).

use std::path::{Path, PathBuf};

use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::export::altitude::AltitudeReference;
use vp4d::export::{ExportFormat, ExportRequest, export_files};
use vp4d::flight::smooth::{self, LimitOverrides, OnViolation, SmoothSettings, Smoothed};
use vp4d::plan::evaluate;
use vp4d::world::World;
use vp4d::world::geo::GeoOrigin;

use crate::io::{human_lines, read_trajectories, write_json};

/// `--format NAME`: one of [`ExportFormat`]'s names.
fn parse_format(name: &str) -> Result<ExportFormat, String> {
    ExportFormat::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = ExportFormat::ALL.iter().map(|f| f.name()).collect();
        format!("expected {}", names.join(", "))
    })
}

/// `--altitude NAME`: one of [`AltitudeReference`]'s names.
fn parse_altitude(name: &str) -> Result<AltitudeReference, String> {
    AltitudeReference::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = AltitudeReference::ALL.iter().map(|r| r.name()).collect();
        format!("expected {}", names.join(", "))
    })
}

#[derive(clap::Args)]
pub struct ExportArgs {
    /// Scenario file.
    file: PathBuf,
    /// The plan (as `vp4d plan --json` writes it, or just its `trajectories`).
    #[arg(long, value_name = "PLAN.json")]
    plan: PathBuf,
    /// Output format: csv, json, qgc-plan, litchi, wpml (DJI .kmz), kml, usd or gltf (`.glb` out: binary glTF).
    #[arg(long, value_parser = parse_format)]
    format: ExportFormat,
    /// What altitudes are measured from: takeoff (the ground below the first waypoint), ellipsoid (WGS84) or
    /// ground (the height map under the drone). Default: ellipsoid for csv, json and kml, takeoff for the missions.
    #[arg(long, value_parser = parse_altitude, value_name = "takeoff|ellipsoid|ground")]
    altitude: Option<AltitudeReference>,
    /// Sample rate, Hz (default 20; qgc-plan, litchi, wpml: one waypoint per plan step unless given).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Output file (`-`: standard output; qgc-plan, litchi and wpml with several drones write FILE's stem + `-d<drone>` per drone).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Geo origin `LAT,LON,ALT[,HEADING]` (degrees, metres, degrees), replacing the scenario's `geo`.
    #[arg(long, value_name = "LAT,LON,ALT[,HEADING]")]
    geo: Option<String>,
    /// Speed limit for every drone, m/s (default: each drone's).
    #[arg(long, value_name = "M/S")]
    max_speed: Option<f64>,
    /// Acceleration limit for every drone, m/s^2 (default: each drone's).
    #[arg(long, value_name = "M/S2")]
    max_acceleration: Option<f64>,
    /// Yaw-rate limit for every drone, rad/s (default: each drone's).
    #[arg(long, value_name = "RAD/S")]
    max_yaw_rate: Option<f64>,
    /// Spacing of the clearance checks, seconds.
    #[arg(long, value_name = "S", default_value_t = smooth::DEFAULT_CHECK_INTERVAL)]
    check_interval: f64,
    /// Write the trajectories even when they fail the clearance check (the violations are reported).
    #[arg(long)]
    allow_unsafe: bool,
    /// Skip scoring the lattice and the smoothed trajectories.
    #[arg(long)]
    no_score: bool,
    /// usd, gltf: write the actors (animated meshes) and the set too.
    #[arg(long)]
    with_scene: bool,
    /// Write the smoothing report (and the scores) as JSON here (`-` for standard output).
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
}

/// `LAT,LON,ALT[,HEADING]`.
fn parse_geo(text: &str) -> vp4d::Result<GeoOrigin> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || vp4d::Error::invalid("--geo", text, "expected LAT,LON,ALT[,HEADING] (degrees, metres, degrees)");
    if !(3..=4).contains(&parts.len()) {
        return Err(bad());
    }
    let v: Vec<f64> = parts.iter().map(|p| p.parse::<f64>().map_err(|_| bad())).collect::<vp4d::Result<_>>()?;
    let g = GeoOrigin { latitude: v[0], longitude: v[1], altitude: v[2], heading: v.get(3).copied().unwrap_or(0.0) };
    g.validate()?;
    Ok(g)
}

/// The smoothing's one-line summary.
pub(crate) fn summary(sm: &Smoothed) -> String {
    let fallbacks: usize = sm.trajectories.iter().map(|t| t.fallback_segments.len()).sum();
    format!(
        "smoothed {} drones: {:.2} s (plan {:.2} s), {} of {} segments re-timed, max lag {:.2} s, {} fallback segments, {}, {:.1} ms",
        sm.trajectories.len(),
        sm.duration(),
        sm.plan_duration(),
        sm.retimed_segments(),
        sm.knot_times.len().saturating_sub(1),
        sm.max_lag(),
        fallbacks,
        if sm.is_clear() {
            "clearance checks passed".to_string()
        } else {
            format!("UNSAFE: {} failed clearance checks", sm.violation_count)
        },
        sm.wall_seconds * 1e3
    )
}

/// The CSV of a smoothing at `rate` Hz, geo columns with `geo`.
pub(crate) fn smooth_csv(world: &World, sm: &Smoothed, rate: f64, geo: Option<&GeoOrigin>) -> vp4d::Result<String> {
    let req = ExportRequest { rate: Some(rate), geo: geo.copied(), ..ExportRequest::new(ExportFormat::Csv) };
    let files = export_files(world, sm, &req)?;
    Ok(files.into_iter().next().map(|f| String::from_utf8_lossy(&f.bytes).into_owned()).unwrap_or_default())
}

fn write_out(out: &Path, bytes: impl AsRef<[u8]>) -> vp4d::Result<()> {
    if out == Path::new("-") {
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        return stdout.write_all(bytes.as_ref()).and_then(|()| stdout.flush()).map_err(|e| vp4d::Error::io(out, e));
    }
    std::fs::write(out, bytes).map_err(|e| vp4d::Error::io(out, e))
}

/// A request's error with the flag that set the field (`--altitude`
/// for `altitude`), so that the message names what the user typed.
fn flagged(e: vp4d::Error) -> vp4d::Error {
    match e.field() {
        f @ ("altitude" | "rate" | "geo" | "with_scene" | "binary") => {
            let flag = match f {
                "geo" => "--format".to_string(),
                "binary" => "--out".to_string(),
                f => format!("--{}", f.replace('_', "-")),
            };
            e.with_field(flag)
        }
        _ => e,
    }
}

/// `FILE` with `-d<drone>` before its extension.
fn per_drone(out: &Path, drone: usize) -> PathBuf {
    let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match out.extension() {
        Some(e) => format!("{stem}-d{drone}.{}", e.to_string_lossy()),
        None => format!("{stem}-d{drone}"),
    };
    out.with_file_name(name)
}

/// Exports; returns whether the trajectories written failed their
/// clearance check (only with `--allow-unsafe`), which the program reports
/// with its own exit code.
pub fn run(a: &ExportArgs) -> vp4d::Result<bool> {
    let s: Scenario = Scenario::load(&a.file)?;
    let w = &s.world;
    let trs = read_trajectories(&s, &a.plan)?;
    let geo = match &a.geo {
        Some(text) => Some(parse_geo(text)?),
        None => s.geo,
    };
    let to_stdout = a.out == Path::new("-");
    let mut req = ExportRequest {
        rate: a.rate,
        geo,
        altitude: a.altitude,
        with_scene: a.with_scene,
        binary: a.format == ExportFormat::Gltf && a.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb")),
        ..ExportRequest::new(a.format)
    };
    req.check().map_err(flagged)?;
    if a.format.per_drone() && to_stdout && trs.len() > 1 {
        return Err(vp4d::Error::invalid(
            "--out",
            "-",
            format!(
                "{} writes one mission file per drone, and the plan has {}: give a file name",
                a.format.name(),
                trs.len()
            ),
        ));
    }
    let settings = SmoothSettings {
        limits: LimitOverrides {
            max_speed: a.max_speed,
            max_acceleration: a.max_acceleration,
            max_yaw_rate: a.max_yaw_rate,
        },
        check_interval: a.check_interval,
        on_violation: if a.allow_unsafe { OnViolation::Flag } else { OnViolation::Refuse },
        ..SmoothSettings::default()
    };
    // Errors name the trajectory, the limit or the flag; the plan file
    // itself has been read.
    let sm = smooth::smooth(w, &trs, &settings)?;
    let say = human_lines(if to_stdout { Some(Path::new("-")) } else { a.json.as_deref() });
    say(format!("{}: {}", w.name(), summary(&sm)));
    for v in sm.violations.iter().take(5) {
        eprintln!("warning: {v}");
    }
    let mut report = sm.report_json();
    if !a.no_score {
        let engine = CoverageEngine::new(w, Default::default())?;
        let lattice = evaluate(w, &engine, &trs)?;
        let smoothed = evaluate(w, &engine, &sm.step_trajectories())?;
        let change = if lattice.mean_view_reward > 0.0 {
            format!(" ({:+.1} %)", 100.0 * (smoothed.mean_view_reward / lattice.mean_view_reward - 1.0))
        } else {
            String::new()
        };
        say(format!(
            "  view reward at the step times: lattice {:.1}, smoothed {:.1}{change}",
            lattice.mean_view_reward, smoothed.mean_view_reward
        ));
        report["lattice_mean_view_reward"] = lattice.mean_view_reward.into();
        report["smoothed_mean_view_reward"] = smoothed.mean_view_reward.into();
        report["smoothed_view_reward_per_step"] = smoothed.view_reward_per_step.clone().into();
    }
    req.report = Some(&report);
    let files = export_files(w, &sm, &req).map_err(flagged)?;
    let mut written = Vec::new();
    for f in &files {
        let path = match f.drone {
            Some(d) if files.len() > 1 => per_drone(&a.out, d),
            _ => a.out.clone(),
        };
        write_out(&path, &f.bytes)?;
        written.push(path);
    }
    if let Some(out) = &a.json {
        write_json(out, &serde_json::to_string_pretty(&report).expect("plain data"))?;
    }
    if !to_stdout {
        let n: usize = files.iter().map(|f| f.samples).sum();
        let list: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let altitudes = match (&req.geo, req.altitude_reference()?) {
            (Some(_), Some(r)) => format!(", altitudes: {}", r.name()),
            _ => String::new(),
        };
        say(format!("wrote {} ({n} samples{altitudes})", list.join(", ")));
    }
    if !sm.is_clear() {
        eprintln!(
            "warning: the trajectories written FAIL their clearance check ({} failed checks; exit code 3)",
            sm.violation_count
        );
    }
    Ok(!sm.is_clear())
}
