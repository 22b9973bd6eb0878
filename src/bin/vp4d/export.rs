//! `vp4d export`: a plan smoothed into flyable trajectories (`flight::smooth`),
//! written for drone and DCC tools (`export::samples`).

use std::path::{Path, PathBuf};

use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::export::ExportFormat;
use vp4d::export::gltf::{self, GltfDrone};
use vp4d::export::samples::{self, ExportDrone, QgcOptions};
use vp4d::export::usd::{self, UsdDrone, UsdOptions};
use vp4d::flight::smooth::{self, LimitOverrides, OnViolation, SmoothSettings, Smoothed};
use vp4d::plan::{Trajectory, evaluate};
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

#[derive(clap::Args)]
pub struct ExportArgs {
    /// Scenario file.
    file: PathBuf,
    /// The plan (as `vp4d plan --json` writes it, or just its `trajectories`).
    #[arg(long, value_name = "PLAN.json")]
    plan: PathBuf,
    /// Output format: csv, json, qgc-plan, litchi, kml, usd or gltf (`.glb` out: binary glTF).
    #[arg(long, value_parser = parse_format)]
    format: ExportFormat,
    /// Sample rate, Hz (default 20; qgc-plan, litchi: one waypoint per plan step unless given).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Output file (`-`: standard output; qgc-plan and litchi with several drones write FILE's stem + `-d<drone>` per drone).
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

/// The names of the trajectories' drones (`drone<k>` for drones the world does not have).
fn names(world: &World, trs: &[Trajectory]) -> Vec<String> {
    trs.iter()
        .map(|t| {
            world
                .drones()
                .get(t.drone)
                .map(|d| d.name.clone())
                .filter(|n| !n.is_empty())
                .unwrap_or_else(|| format!("drone{}", t.drone))
        })
        .collect()
}

/// What the writers take: each trajectory with its name and samples.
fn export_drones<'a>(
    sm: &Smoothed,
    names: &'a [String],
    samples: &'a [Vec<vp4d::flight::smooth::Sample>],
) -> Vec<ExportDrone<'a>> {
    sm.trajectories
        .iter()
        .zip(names)
        .zip(samples)
        .map(|((t, n), s)| ExportDrone { drone: t.drone, name: n, samples: s })
        .collect()
}

/// The CSV of a smoothing at `rate` Hz, geo columns with `geo`.
pub(crate) fn smooth_csv(
    world: &World,
    trs: &[Trajectory],
    sm: &Smoothed,
    rate: f64,
    geo: Option<&GeoOrigin>,
) -> vp4d::Result<String> {
    let names = names(world, trs);
    let samples = sm.trajectories.iter().map(|t| t.samples(rate)).collect::<vp4d::Result<Vec<_>>>()?;
    let drones = export_drones(sm, &names, &samples);
    Ok(samples::csv(&drones, geo))
}

fn write_out(out: &Path, text: &str) -> vp4d::Result<()> {
    if out == Path::new("-") {
        print!("{text}");
        return Ok(());
    }
    std::fs::write(out, text).map_err(|e| vp4d::Error::io(out, e))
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
    if let Some(r) = a.rate {
        if !(r.is_finite() && r > 0.0 && r <= 1000.0) {
            return Err(vp4d::Error::invalid("--rate", r, "must be within (0, 1000] Hz"));
        }
    }
    if a.with_scene && !matches!(a.format, ExportFormat::Usd | ExportFormat::Gltf) {
        return Err(vp4d::Error::invalid(
            "--with-scene",
            a.format.name(),
            "only the usd and gltf formats carry the scene",
        ));
    }
    let needs_geo = a.format.needs_geo();
    let to_stdout = a.out == Path::new("-");
    if matches!(a.format, ExportFormat::QgcPlan | ExportFormat::Litchi) && to_stdout && trs.len() > 1 {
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
    if needs_geo && geo.is_none() {
        return Err(vp4d::Error::invalid(
            "--format",
            a.format.name(),
            "needs a geo origin: add `geo: {latitude, longitude, altitude, heading}` to the scenario, or pass --geo LAT,LON,ALT[,HEADING]",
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
    let names = names(w, &trs);
    let rate = a.rate.unwrap_or(smooth::DEFAULT_SAMPLE_RATE);
    let samples = sm
        .trajectories
        .iter()
        .map(|t| match (a.format, a.rate) {
            // A mission's waypoints: the step poses on the smooth path.
            (ExportFormat::QgcPlan | ExportFormat::Litchi, None) => Ok(t.knot_samples()),
            _ => t.samples(rate),
        })
        .collect::<vp4d::Result<Vec<_>>>()?;
    let drones = export_drones(&sm, &names, &samples);
    let written = match a.format {
        ExportFormat::Csv => {
            write_out(&a.out, &samples::csv(&drones, geo.as_ref()))?;
            vec![a.out.clone()]
        }
        ExportFormat::Json => {
            let mut v = samples::json(&drones, geo.as_ref());
            v["smoothing"] = report.clone();
            write_out(&a.out, &(serde_json::to_string_pretty(&v).expect("plain data") + "\n"))?;
            vec![a.out.clone()]
        }
        ExportFormat::Kml => {
            let Some(g) = geo.as_ref() else { unreachable!("checked above") };
            write_out(&a.out, &samples::kml(&drones, g, w.name()))?;
            vec![a.out.clone()]
        }
        ExportFormat::Usd => {
            let cameras: Vec<UsdDrone> =
                drones.iter().map(|d| UsdDrone { drone: *d, camera: w.drones()[d.drone].camera }).collect();
            let options = UsdOptions { rate, scene: a.with_scene };
            write_out(&a.out, &usd::usda(w, &cameras, &options))?;
            vec![a.out.clone()]
        }
        ExportFormat::Gltf => {
            let cameras: Vec<GltfDrone> =
                drones.iter().map(|d| GltfDrone { drone: *d, camera: w.drones()[d.drone].camera }).collect();
            let (doc, bytes) = gltf::gltf(w, &cameras, a.with_scene);
            let binary = a.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
            if binary {
                let glb = gltf::to_glb(&doc, &bytes).ok_or_else(|| {
                    vp4d::Error::invalid("--out", a.out.display(), "over the 4 GiB a .glb holds: write a .gltf")
                })?;
                std::fs::write(&a.out, glb).map_err(|e| vp4d::Error::io(&a.out, e))?;
            } else {
                write_out(&a.out, &gltf::to_gltf_text(doc, &bytes))?;
            }
            vec![a.out.clone()]
        }
        ExportFormat::QgcPlan | ExportFormat::Litchi => {
            let Some(g) = geo.as_ref() else { unreachable!("checked above") };
            let mut paths = Vec::new();
            for d in &drones {
                let path = if drones.len() == 1 || to_stdout { a.out.clone() } else { per_drone(&a.out, d.drone) };
                let text = match a.format {
                    ExportFormat::Litchi => samples::litchi(d, g),
                    _ => samples::qgc_plan(d, g, &QgcOptions::default()),
                };
                write_out(&path, &text)?;
                paths.push(path);
            }
            paths
        }
    };
    if let Some(out) = &a.json {
        write_json(out, &serde_json::to_string_pretty(&report).expect("plain data"))?;
    }
    if !to_stdout {
        let n: usize = samples.iter().map(Vec::len).sum();
        let list: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        say(format!("wrote {} ({n} samples)", list.join(", ")));
    }
    if !sm.is_clear() {
        eprintln!(
            "warning: the trajectories written FAIL their clearance check ({} failed checks; exit code 3)",
            sm.violation_count
        );
    }
    Ok(!sm.is_clear())
}
