//! One export, from a smoothing to the bytes of its files: what `vp4d
//! export`, the C ABI (`vp4d_smooth_export`) and through it Python and C#
//! share, so that every host writes the same bytes for the same request.
//!
//! The request is validated here (rate, geo origin, altitude reference,
//! scene), with errors naming the request's field (`rate`, `geo`,
//! `altitude`, `with_scene`, `drone`); the CLI names its flags instead.

use serde_json::Value;

use crate::export::ExportFormat;
use crate::export::altitude::{AltitudeReference, GeoFrame};
use crate::export::gltf::{self, GltfDrone};
use crate::export::samples::{self, ExportDrone, QgcOptions};
use crate::export::usd::{self, UsdDrone, UsdOptions};
use crate::export::wpml::{self, WpmlOptions};
use crate::flight::smooth::{DEFAULT_SAMPLE_RATE, Sample, Smoothed};
use crate::world::{GeoOrigin, World};
use crate::{Error, Result};

/// The highest sample rate an export takes, Hz.
pub const MAX_RATE: f64 = 1000.0;

/// What to write.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportRequest<'a> {
    /// The format.
    pub format: ExportFormat,
    /// Sample rate, Hz; `None`: [`DEFAULT_SAMPLE_RATE`], or for the
    /// missions (`qgc-plan`, `litchi`, `wpml`) a waypoint per plan step.
    pub rate: Option<f64>,
    /// The geo origin (the scenario's, or the caller's).
    pub geo: Option<GeoOrigin>,
    /// What altitudes are measured from; `None`: the format's default
    /// ([`ExportFormat::altitudes`]).
    pub altitude: Option<AltitudeReference>,
    /// `usd`, `gltf`: write the actors and the set too.
    pub with_scene: bool,
    /// Only this trajectory (its index in the smoothing); `None`: all.
    pub drone: Option<usize>,
    /// `json`: the smoothing report to add as `smoothing`.
    pub report: Option<&'a Value>,
    /// `.glb` rather than `.gltf` text.
    pub binary: bool,
}

impl ExportRequest<'_> {
    /// A request for `format` with every default.
    pub fn new(format: ExportFormat) -> Self {
        ExportRequest {
            format,
            rate: None,
            geo: None,
            altitude: None,
            with_scene: false,
            drone: None,
            report: None,
            binary: false,
        }
    }

    /// The altitude reference written: the one asked for, else the
    /// format's default; an error naming `altitude` where the format has
    /// no altitudes or cannot state that one.
    pub fn altitude_reference(&self) -> Result<Option<AltitudeReference>> {
        let supported = self.format.altitudes();
        let Some(r) = self.altitude else { return Ok(supported.first().copied()) };
        let name = self.format.name();
        if supported.is_empty() {
            return Err(Error::invalid(
                "altitude",
                r.name(),
                format!("{name} writes the scene's own frame (z up, metres), not altitudes"),
            ));
        }
        if self.geo.is_none() {
            return Err(Error::invalid(
                "altitude",
                r.name(),
                format!("{name} writes altitudes only with a geo origin (the scenario's `geo`, or one given)"),
            ));
        }
        if !supported.contains(&r) {
            let names: Vec<&str> = supported.iter().map(|r| r.name()).collect();
            return Err(Error::invalid(
                "altitude",
                r.name(),
                format!("{name} states altitudes {} only", names.join(" or ")),
            ));
        }
        Ok(Some(r))
    }

    /// Checks everything but the drone index, before anything is smoothed.
    pub fn check(&self) -> Result<()> {
        if let Some(r) = self.rate {
            if !(r.is_finite() && r > 0.0 && r <= MAX_RATE) {
                return Err(Error::invalid("rate", r, format!("must be within (0, {MAX_RATE}] Hz")));
            }
        }
        if let Some(g) = &self.geo {
            g.validate()?;
        }
        if self.with_scene && !matches!(self.format, ExportFormat::Usd | ExportFormat::Gltf) {
            return Err(Error::invalid(
                "with_scene",
                self.format.name(),
                "only the usd and gltf formats carry the scene",
            ));
        }
        if self.format.needs_geo() && self.geo.is_none() {
            return Err(Error::invalid(
                "geo",
                self.format.name(),
                "the format needs a geo origin: add `geo: {latitude, longitude, altitude, heading}` to the scenario, or give one",
            ));
        }
        self.altitude_reference()?;
        Ok(())
    }

    fn validate(&self, sm: &Smoothed) -> Result<()> {
        self.check()?;
        if let Some(d) = self.drone {
            if d >= sm.trajectories.len() {
                return Err(Error::invalid(
                    "drone",
                    d,
                    format!("the smoothing has {} trajectories", sm.trajectories.len()),
                ));
            }
        }
        Ok(())
    }
}

/// One file of an export.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportFile {
    /// The drone (its trajectory's `drone`) of a per-drone format's file;
    /// `None` for a file of every drone.
    pub drone: Option<usize>,
    /// The file's bytes (UTF-8 text, or `.glb` and `.kmz` binary).
    pub bytes: Vec<u8>,
    /// The samples (waypoints for the missions) it holds.
    pub samples: usize,
}

/// The names of the trajectories' drones (`drone<k>` for drones the world
/// does not have, or has without a name).
pub fn drone_names(world: &World, sm: &Smoothed) -> Vec<String> {
    sm.trajectories
        .iter()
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

/// The samples a request writes for each chosen trajectory.
fn request_samples(sm: &Smoothed, req: &ExportRequest) -> Result<Vec<Vec<Sample>>> {
    sm.trajectories
        .iter()
        .enumerate()
        .filter(|(i, _)| req.drone.is_none_or(|d| d == *i))
        .map(|(_, t)| match (req.format.per_drone(), req.rate) {
            // A mission's waypoints: the step poses on the smooth path.
            (true, None) => Ok(t.knot_samples()),
            _ => t.samples(req.rate.unwrap_or(DEFAULT_SAMPLE_RATE)),
        })
        .collect()
}

/// Writes `sm` as `req` asks: one file, or one per drone for the
/// per-drone formats ([`ExportFormat::per_drone`]).
pub fn export_files(world: &World, sm: &Smoothed, req: &ExportRequest) -> Result<Vec<ExportFile>> {
    req.validate(sm)?;
    let reference = req.altitude_reference()?.unwrap_or(AltitudeReference::Ellipsoid);
    let names = drone_names(world, sm);
    let samples = request_samples(sm, req)?;
    let chosen: Vec<usize> = (0..sm.trajectories.len()).filter(|i| req.drone.is_none_or(|d| d == *i)).collect();
    let drones: Vec<ExportDrone> = chosen
        .iter()
        .zip(&samples)
        .map(|(&i, s)| ExportDrone { drone: sm.trajectories[i].drone, name: &names[i], samples: s })
        .collect();
    let cameras = || chosen.iter().map(|&i| sm.trajectories[i].camera);
    let frame = req.geo.as_ref().map(|g| GeoFrame::new(g, reference).over(world.map()));
    let total = samples.iter().map(Vec::len).sum();
    let one = |bytes: Vec<u8>| Ok(vec![ExportFile { drone: None, bytes, samples: total }]);
    match req.format {
        ExportFormat::Csv => one(samples::csv(&drones, frame.as_ref()).into_bytes()),
        ExportFormat::Json => {
            let mut v = samples::json(&drones, frame.as_ref());
            if let Some(r) = req.report {
                v["smoothing"] = r.clone();
            }
            // A Value always serialises.
            one((serde_json::to_string_pretty(&v).unwrap_or_default() + "\n").into_bytes())
        }
        ExportFormat::Kml => {
            let Some(g) = frame.as_ref() else { unreachable!("validated") };
            one(samples::kml(&drones, g, world.name())?.into_bytes())
        }
        ExportFormat::Usd => {
            let cameras: Vec<UsdDrone> =
                drones.iter().zip(cameras()).map(|(d, camera)| UsdDrone { drone: *d, camera }).collect();
            let options = UsdOptions { rate: req.rate.unwrap_or(DEFAULT_SAMPLE_RATE), scene: req.with_scene };
            one(usd::usda(world, &cameras, &options).into_bytes())
        }
        ExportFormat::Gltf => {
            let cameras: Vec<GltfDrone> =
                drones.iter().zip(cameras()).map(|(d, camera)| GltfDrone { drone: *d, camera }).collect();
            let (doc, bytes) = gltf::gltf(world, &cameras, req.with_scene);
            if req.binary {
                let glb = gltf::to_glb(&doc, &bytes).ok_or_else(|| {
                    Error::too_large("binary", bytes.len(), "over the 4 GiB a .glb holds: write a .gltf")
                })?;
                one(glb)
            } else {
                one(gltf::to_gltf_text(doc, &bytes).into_bytes())
            }
        }
        ExportFormat::QgcPlan | ExportFormat::Litchi | ExportFormat::Wpml => {
            let Some(g) = frame.as_ref() else { unreachable!("validated") };
            drones
                .iter()
                .map(|d| {
                    let bytes = match req.format {
                        ExportFormat::Litchi => samples::litchi(d, g)?.into_bytes(),
                        ExportFormat::Wpml => wpml::kmz(d, g, &WpmlOptions::default()).ok_or_else(|| {
                            Error::too_large("rate", d.samples.len(), "waypoints: over the 4 GiB a .kmz holds")
                        })?,
                        _ => samples::qgc_plan(d, g, &QgcOptions::default()).into_bytes(),
                    };
                    Ok(ExportFile { drone: Some(d.drone), bytes, samples: d.samples.len() })
                })
                .collect()
        }
    }
}
