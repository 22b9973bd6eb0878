//! The one-screen summary of `vp4d validate`.

use vp4d::Scenario;
use vp4d::world::{ActorShape, MotionModel, Profile, StartHeading};

/// The summary text of a loaded scenario.
pub fn summary(s: &Scenario) -> String {
    use std::fmt::Write;
    let w = &s.world;
    let m = w.map();
    let mut out = String::new();
    let profile = match w.profile() {
        Profile::Native => "native",
        Profile::GreedyPerspectives => "GreedyPerspectives",
    };
    let _ = writeln!(out, "scenario  {} ({profile} conventions)", w.name());
    let (lo, hi) = m.extent();
    let _ = writeln!(
        out,
        "map       {} x {} cells of {} m, x {}..{} m, y {}..{} m, max height {} m, {} occluding cells",
        m.nx(),
        m.ny(),
        m.cell_size(),
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        m.max_height(),
        m.occluder_count()
    );
    let set = w.set();
    if !set.is_empty() {
        let _ = writeln!(out, "set       {} meshes, {} triangles", set.meshes().len(), set.triangle_count());
    }
    if let Some(src) = &s.source {
        let _ = writeln!(
            out,
            "scene     {} from t = {} s ({} actor nodes, {} camera nodes)",
            src.file.display(),
            src.start,
            src.actors.len(),
            src.drones.len()
        );
    }
    let mut altitudes: Vec<f64> = w.drones().iter().map(|d| d.start.z).collect();
    altitudes.sort_by(f64::total_cmp);
    altitudes.dedup();
    for z in altitudes {
        let _ = writeln!(out, "obstacles {} cells at or above {z} m (drone altitude)", m.obstacle_count(z));
    }
    let t = w.time();
    let _ = writeln!(out, "time      {} steps of {} s ({:.2} s)", t.horizon, t.step, t.horizon as f64 * t.step);
    let _ = writeln!(out, "actors    {} with {} faces in all", w.actors().len(), w.face_count());
    for a in w.actors() {
        let shape = match a.shape() {
            ActorShape::Box { length, width, height, .. } => format!("box {length} x {width} x {height} m"),
            ActorShape::Cylinder { sides, radius, height } => {
                format!("{sides}-sided cylinder r {radius} m, h {height} m")
            }
            ActorShape::Mesh { triangles, .. } => format!("mesh of {} triangles", triangles.len()),
            ActorShape::Deforming(m) => {
                format!("deforming mesh of {} triangles x {} frames", m.triangles.len(), m.frames.len())
            }
        };
        let (p0, p1) = (a.pose(0), a.pose(t.horizon - 1));
        let _ = writeln!(
            out,
            "  {:<10} {shape}, {} faces, ({:.2}, {:.2}) -> ({:.2}, {:.2})",
            a.name(),
            a.faces().len(),
            p0.x,
            p0.y,
            p1.x,
            p1.y
        );
    }
    for w in &s.warnings {
        let _ = writeln!(out, "warning   {w}");
    }
    let _ = writeln!(out, "drones    {}", w.drones().len());
    for (d, drone) in w.drones().iter().enumerate() {
        let (i, j, k) = w.start_state(d);
        let c = &drone.camera;
        let _ = writeln!(
            out,
            "  {:<10} start ({}, {}, {}) yaw {:.1} deg -> cell ({i}, {j}) heading {k}; camera f {} px {}x{} tilt {} rad; {} m/s, {} rad/s",
            drone.name,
            drone.start.x,
            drone.start.y,
            drone.start.z,
            drone.start.yaw.to_degrees(),
            c.focal_px,
            c.width,
            c.height,
            c.tilt,
            drone.limits.max_speed,
            drone.limits.max_yaw_rate
        );
    }
    let l = w.lattice();
    let _ = writeln!(
        out,
        "lattice   {} headings from {:.1} deg, start heading {}, motion {}; render scale {}",
        l.headings,
        l.heading_zero_yaw.to_degrees(),
        match l.start_heading {
            StartHeading::Nearest => "nearest",
            StartHeading::Truncate => "truncated",
        },
        match l.motion {
            MotionModel::Dynamic => "dynamic (primitives within every limit)",
            MotionModel::Limits => "from limits",
            MotionModel::OneCell => "one cell",
        },
        w.render_scale()
    );
    if let Some(p) = &s.planner {
        let _ = writeln!(
            out,
            "planner   {:?}, {} iteration(s), inter-robot constraints {}",
            p.method,
            p.iterations,
            if p.inter_robot_constraints { "on" } else { "off" }
        );
    }
    out
}
