//! `vp4d cluster`: groups of images from a COLMAP model or a CSV of poses
//! (thesis chapter 2; `vp4d::cluster`), as JSON, with a top-down picture.

use std::path::PathBuf;
use std::time::Instant;

use glam::DVec2;
use vp4d::cluster::{self, ClusterSettings, Grouping, Method, Model, ModelSource, Plane, Target};

use crate::io::{human_lines, write_json};
use crate::pictures::{Canvas, Rgb};

#[derive(clap::Args)]
pub struct ClusterArgs {
    /// A COLMAP model folder (text or binary: cameras, images, optionally points3D) or a CSV of poses.
    model: PathBuf,
    /// sequence | grid | ray-ground | shared-points
    #[arg(long)]
    method: String,
    /// Groups of exactly N images.
    #[arg(long, value_name = "N", conflicts_with = "clusters", required_unless_present = "clusters")]
    size: Option<usize>,
    /// K clusters that partition the images.
    #[arg(long, value_name = "K")]
    clusters: Option<usize>,
    /// Seed of the K-medoids start and the ground fit.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The ground plane `a,b,c,d` (a x + b y + c z + d = 0, normal towards the cameras); default: fitted to the tie points.
    #[arg(long, value_name = "A,B,C,D")]
    ground: Option<String>,
    /// Write the groups and their quality as JSON here (`-` for standard output).
    #[arg(long, value_name = "OUT")]
    json: PathBuf,
    /// Write `clusters.png` (the cameras from above, coloured by group) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn parse_ground(text: &str) -> vp4d::Result<Plane> {
    let v: Vec<f64> =
        text.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| {
            vp4d::Error::invalid("--ground", text, "expected A,B,C,D (the plane a x + b y + c z + d = 0)")
        })?;
    match v[..] {
        [a, b, c, d] => Plane::from_coefficients(a, b, c, d),
        _ => Err(vp4d::Error::invalid("--ground", text, "expected four numbers A,B,C,D")),
    }
}

/// The JSON of a grouping: image ids (COLMAP's, or CSV row numbers).
fn json(model: &Model, g: &Grouping, target: Target, seconds: f64) -> serde_json::Value {
    let ids = |v: &[usize]| v.iter().map(|&i| model.images[i].id).collect::<Vec<u32>>();
    let q = &g.quality;
    serde_json::json!({
        "schema": "vp4d-clusters/1",
        "method": g.method.name(),
        "target": match target {
            Target::Size(n) => serde_json::json!({"size": n}),
            Target::Clusters(k) => serde_json::json!({"clusters": k}),
        },
        "source": match model.source {
            ModelSource::ColmapText => "colmap-text",
            ModelSource::ColmapBinary => "colmap-binary",
            ModelSource::Csv => "csv",
        },
        "ids": if model.source == ModelSource::Csv { "row numbers from 0" } else { "COLMAP image ids" },
        "images": model.images.len(),
        "points": model.points.len(),
        "groups": g.groups.iter().map(|gr| ids(gr)).collect::<Vec<_>>(),
        "medoids": g.medoids.as_ref().map(|m| ids(m)),
        "quality": {
            "mean_shared_points": q.mean_shared_points,
            "mean_view_angle_deg": q.mean_view_angle_deg,
            "mean_footprint_overlap": q.mean_footprint_overlap,
            "group_sizes": q.group_sizes,
            "images_in_no_group": q.images_in_no_group,
            "images_in_several_groups": q.images_in_several_groups,
        },
        "ground": g.ground.map(|p| serde_json::json!({"normal": p.normal.to_array(), "point": p.point.to_array()})),
        "wall_seconds": seconds,
    })
}

/// A distinct colour per group (golden-angle hues).
fn group_colour(k: usize) -> Rgb {
    vp4d::export::palette::hsl((k as f64 * 0.381_966) % 1.0, 0.75, 0.5)
}

/// The cameras from above (on the ground plane, or x-y without one), each
/// coloured by its first group, medoids ringed, tie points grey.
fn picture(model: &Model, g: &Grouping) -> Canvas {
    let plane = g.ground.unwrap_or(Plane { normal: glam::DVec3::Z, point: glam::DVec3::ZERO });
    let cams: Vec<DVec2> = model.images.iter().map(|im| plane.project(im.center())).collect();
    let step = (model.points.len() / 20_000).max(1);
    let pts: Vec<DVec2> = model.points.iter().step_by(step).map(|p| plane.project(p.xyz)).collect();
    let (lo, hi) = cams
        .iter()
        .chain(&pts)
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(l, h), p| (l.min(*p), h.max(*p)));
    let (w, h, margin) = (900.0, 900.0, 40.0);
    let scale = ((w - 2.0 * margin) / (hi.x - lo.x).max(1e-9)).min((h - 2.0 * margin) / (hi.y - lo.y).max(1e-9));
    let at = |p: DVec2| (margin + (p.x - lo.x) * scale, h - margin - (p.y - lo.y) * scale);
    let mut canvas = Canvas::new(w as u32, h as u32 + 30, [255, 255, 255]);
    for p in &pts {
        let (x, y) = at(*p);
        canvas.disc(x, y, 0.8, [200, 200, 200]);
    }
    let mut first = vec![usize::MAX; model.images.len()];
    for (k, gr) in g.groups.iter().enumerate() {
        for &i in gr {
            if first[i] == usize::MAX {
                first[i] = k;
            }
        }
    }
    for (i, p) in cams.iter().enumerate() {
        let (x, y) = at(*p);
        let c = if first[i] == usize::MAX { [0, 0, 0] } else { group_colour(first[i]) };
        canvas.disc(x, y, 4.0, c);
    }
    for &m in g.medoids.iter().flatten() {
        let (x, y) = at(cams[m]);
        canvas.disc(x, y, 7.0, [0, 0, 0]);
        canvas.disc(x, y, 5.0, group_colour(first[m]));
    }
    canvas.text(
        10,
        h as i64 + 8,
        &format!("{}: {} groups, {} images", g.method.name(), g.groups.len(), model.images.len()),
        2,
        [0, 0, 0],
    );
    canvas
}

pub fn run(a: &ClusterArgs) -> vp4d::Result<()> {
    let method = Method::from_name(&a.method).ok_or_else(|| {
        vp4d::Error::invalid("--method", &a.method, "expected sequence, grid, ray-ground or shared-points")
    })?;
    let target = match (a.size, a.clusters) {
        (Some(n), None) => Target::Size(n),
        (None, Some(k)) => Target::Clusters(k),
        _ => return Err(vp4d::Error::invalid("--size/--clusters", "both or neither", "give exactly one")),
    };
    let ground = a.ground.as_deref().map(parse_ground).transpose()?;
    let model = cluster::colmap::load(&a.model)?;
    let started = Instant::now();
    let g = cluster::cluster(&model, &ClusterSettings { method, target, seed: a.seed, ground })?;
    let seconds = started.elapsed().as_secs_f64();
    let say = human_lines(Some(&a.json));
    let q = &g.quality;
    let opt = |v: Option<f64>, unit: &str| v.map_or("n/a".to_string(), |v| format!("{v:.3}{unit}"));
    say(format!(
        "{}: {} images, {} tie points; {}: {} groups (sizes {}..{}), mean shared points {}, mean view angle {:.1} deg, mean footprint overlap {}, {} images in no group, {} in several; {:.2} s",
        a.model.display(),
        model.images.len(),
        model.points.len(),
        method.name(),
        g.groups.len(),
        q.group_sizes.iter().min().unwrap_or(&0),
        q.group_sizes.iter().max().unwrap_or(&0),
        opt(q.mean_shared_points, ""),
        q.mean_view_angle_deg,
        opt(q.mean_footprint_overlap, ""),
        q.images_in_no_group,
        q.images_in_several_groups,
        seconds
    ));
    write_json(&a.json, &serde_json::to_string_pretty(&json(&model, &g, target, seconds)).expect("plain data"))?;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| vp4d::Error::io(dir, e))?;
        let path = dir.join("clusters.png");
        picture(&model, &g).save(&path)?;
        say(format!("wrote {}", path.display()));
    }
    Ok(())
}
