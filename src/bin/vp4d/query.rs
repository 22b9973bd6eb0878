//! `vp4d query`: one drone's view at one time step, as a table, as JSON and
//! as an id-coloured picture (thesis fig. 3.8b).

use std::path::PathBuf;

use serde::Serialize;
use vp4d::coverage::{BACKGROUND, CoverageEngine, CoverageOptions, IdImage, OCCLUDER};
use vp4d::export::palette::hsl;
use vp4d::plan::Lattice;
use vp4d::world::DronePose;

use crate::io::StartsArgs;

#[derive(clap::Args)]
pub struct QueryArgs {
    /// Scenario file.
    file: PathBuf,
    /// Drone index (its camera is used).
    #[arg(long, default_value_t = 0)]
    drone: usize,
    /// Time step.
    #[arg(long, default_value_t = 0)]
    t: usize,
    /// Camera pose `x,y,z,yaw` in native conventions (metres, radians, yaw 0
    /// along +x), also on GreedyPerspectives worlds. Default: the drone's
    /// start lattice state (cell centre, lattice heading, start altitude).
    #[arg(long, value_name = "X,Y,Z,YAW", allow_hyphen_values = true)]
    pose: Option<String>,
    /// Render scale in (0, 1]; default: the world's (0.1 on GreedyPerspectives worlds).
    #[arg(long)]
    render_scale: Option<f64>,
    /// Renderer: auto (a hardware GPU if the build has one, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// Write the id-coloured view here (PNG, render resolution).
    #[arg(long, value_name = "OUT.png")]
    png: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    starts: StartsArgs,
}

#[derive(Serialize)]
struct FaceJson {
    actor: usize,
    face: usize,
    pixels: f64,
    ppa: f64,
}

#[derive(Serialize)]
struct ActorJson {
    actor: usize,
    name: String,
    pixels: f64,
}

#[derive(Serialize)]
struct PoseJson {
    x: f64,
    y: f64,
    z: f64,
    yaw: f64,
}

#[derive(Serialize)]
struct QueryJson {
    faces: Vec<FaceJson>,
    actors: Vec<ActorJson>,
    drone: usize,
    t: usize,
    pose: PoseJson,
    render_scale: f64,
    image: [u32; 2],
    /// What rendered: `cpu` or `gpu: <adapter> (<type>, <api>)`.
    backend: String,
}

fn parse_pose(text: &str) -> vp4d::Result<DronePose> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || vp4d::Error::invalid("--pose", text, "expected four numbers x,y,z,yaw");
    if parts.len() != 4 {
        return Err(bad());
    }
    let v: Vec<f64> = parts.iter().map(|p| p.parse::<f64>().map_err(|_| bad())).collect::<vp4d::Result<_>>()?;
    Ok(DronePose::new(v[0], v[1], v[2], v[3]))
}

/// A colour per face: hue by actor, lightness by face; occluders grey.
fn colour(owner: u32, faces_of: &[usize]) -> [u8; 3] {
    match owner {
        BACKGROUND => [236, 240, 244],
        OCCLUDER => [128, 128, 128],
        face => {
            let actor = faces_of.partition_point(|&o| o <= face as usize) - 1;
            let within = face as usize - faces_of[actor];
            let count = (faces_of[actor + 1] - faces_of[actor]).max(1);
            let hue = (actor as f64 * 0.618_033_988_75).fract();
            let light = 0.35 + 0.4 * (within as f64 / count as f64);
            hsl(hue, 0.75, light)
        }
    }
}

/// Writes an id image as an RGB PNG.
pub fn write_png(path: &std::path::Path, img: &IdImage, faces_of: &[usize]) -> vp4d::Result<()> {
    let io = |e: std::io::Error| vp4d::Error::io(path, e);
    let file = std::fs::File::create(path).map_err(io)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), img.width, img.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let data: Vec<u8> = img.owners.iter().flat_map(|&o| colour(o, faces_of)).collect();
    let mut w = enc.write_header().map_err(|e| io(std::io::Error::other(e)))?;
    w.write_image_data(&data).map_err(|e| io(std::io::Error::other(e)))?;
    w.finish().map_err(|e| io(std::io::Error::other(e)))
}

pub fn run(a: &QueryArgs) -> vp4d::Result<()> {
    let s = crate::io::load(&a.file, &a.starts)?;
    let w = &s.world;
    if a.drone >= w.drones().len() {
        return Err(vp4d::Error::invalid("--drone", a.drone, format!("the world has {} drones", w.drones().len())));
    }
    let pose = match &a.pose {
        Some(p) => parse_pose(p)?,
        None => {
            let l = Lattice::new(w, a.drone);
            l.pose(l.start())
        }
    };
    let backend = vp4d::coverage::Backend::parse("--backend", &a.backend)?;
    let engine =
        CoverageEngine::new(w, CoverageOptions { render_scale: a.render_scale, backend, ..Default::default() })?;
    let camera = w.drones()[a.drone].camera;
    let img = engine.query(&camera, &pose, a.t)?;
    let view = engine.view(&camera, &pose);
    if let Some(path) = &a.png {
        write_png(path, &engine.id_image(&camera, &pose, a.t)?, &engine.layout().offsets)?;
    }
    let faces: Vec<FaceJson> = img
        .faces()
        .filter(|f| f.pixels > 0.0)
        .map(|f| FaceJson { actor: f.actor, face: f.face, pixels: f.pixels, ppa: f.ppa })
        .collect();
    let actors: Vec<ActorJson> = w
        .actors()
        .iter()
        .enumerate()
        .map(|(i, act)| ActorJson { actor: i, name: act.name().to_string(), pixels: img.actor_pixels(i) })
        .collect();
    if a.json {
        let out = QueryJson {
            faces,
            actors,
            drone: a.drone,
            t: a.t,
            pose: PoseJson { x: pose.x, y: pose.y, z: pose.z, yaw: pose.yaw },
            render_scale: engine.render_scale(),
            image: [view.width, view.height],
            backend: engine.backend().to_string(),
        };
        println!("{}", serde_json::to_string(&out).expect("plain data serialises"));
        return Ok(());
    }
    println!(
        "drone {} at ({:.3}, {:.3}, {:.3}) yaw {:.1} deg, t = {}; render {}x{} (scale {}, {})",
        a.drone,
        pose.x,
        pose.y,
        pose.z,
        pose.yaw.to_degrees(),
        a.t,
        view.width,
        view.height,
        engine.render_scale(),
        engine.backend()
    );
    println!("{:>6} {:>5} {:>12} {:>12}", "actor", "face", "pixels", "ppa px/m2");
    for f in &faces {
        println!("{:>6} {:>5} {:>12.0} {:>12.1}", f.actor, f.face, f.pixels, f.ppa);
    }
    for act in &actors {
        println!("actor {} ({}): {:.0} pixels", act.actor, act.name, act.pixels);
    }
    if let Some(path) = &a.png {
        println!("wrote {}", path.display());
    }
    Ok(())
}
