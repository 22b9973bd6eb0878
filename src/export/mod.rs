//! Plans and flights written for other programs: the plan as JSON
//! (`vp4d-plan/1`, and its trajectories read back; [`plan_json`]) and the
//! flown samples as CSV, JSON, QGroundControl missions and KML
//! ([`samples`]), DJI WPML missions ([`wpml`], in a [`zip`] archive), and
//! as a USD stage ([`usd`]) or glTF ([`gltf`]) of cameras, with altitudes
//! in the reference asked for ([`altitude`]), in the colours of
//! [`palette`], which the CLI's pictures use too. Pure functions from values to text: nothing here reads or
//! writes files, and nothing plans.

pub mod altitude;
pub mod gltf;
pub mod palette;
pub mod plan_json;
pub mod request;
pub mod samples;
pub mod usd;
pub mod wpml;
pub mod zip;

use altitude::AltitudeReference;
pub use request::{ExportFile, ExportRequest, export_files};

/// The formats a flight is written in (`vp4d export --format NAME`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// `drone,t,x,y,z,yaw,pitch,vx,vy,vz` rows (geo columns appended with a geo origin).
    Csv,
    /// Samples per drone (`vp4d-samples/1`), with the smoothing report.
    Json,
    /// QGroundControl `.plan` missions (one file per drone; needs a geo origin).
    QgcPlan,
    /// A Google Earth path per drone (needs a geo origin).
    Kml,
    /// A USD stage (`.usda`): a camera per drone on its trajectory, optionally the scene.
    Usd,
    /// glTF 2.0 (`.gltf`, or binary `.glb`): animated camera nodes, optionally the scene.
    Gltf,
    /// A Litchi mission CSV per drone (needs a geo origin).
    Litchi,
    /// A DJI WPML mission (`.kmz`) per drone (needs a geo origin).
    Wpml,
}

impl ExportFormat {
    /// Every format.
    pub const ALL: [ExportFormat; 8] = [
        ExportFormat::Csv,
        ExportFormat::Json,
        ExportFormat::QgcPlan,
        ExportFormat::Kml,
        ExportFormat::Usd,
        ExportFormat::Gltf,
        ExportFormat::Litchi,
        ExportFormat::Wpml,
    ];

    /// The name a user gives (`--format`).
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::Csv => "csv",
            ExportFormat::Json => "json",
            ExportFormat::QgcPlan => "qgc-plan",
            ExportFormat::Kml => "kml",
            ExportFormat::Usd => "usd",
            ExportFormat::Gltf => "gltf",
            ExportFormat::Litchi => "litchi",
            ExportFormat::Wpml => "wpml",
        }
    }

    /// The format of a name, if it is one.
    pub fn from_name(name: &str) -> Option<ExportFormat> {
        ExportFormat::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether it is written in WGS84 coordinates, so needs a geo origin.
    pub fn needs_geo(self) -> bool {
        matches!(self, ExportFormat::QgcPlan | ExportFormat::Kml | ExportFormat::Litchi | ExportFormat::Wpml)
    }

    /// The altitude references it can state, its default first; empty for
    /// the formats in the scene's own frame (`usd`, `gltf`). CSV and JSON
    /// carry altitudes only with a geo origin.
    pub fn altitudes(self) -> &'static [AltitudeReference] {
        use AltitudeReference::*;
        match self {
            ExportFormat::Csv | ExportFormat::Json => &[Ellipsoid, Takeoff, Ground],
            ExportFormat::QgcPlan | ExportFormat::Wpml => &[Takeoff, Ellipsoid, Ground],
            ExportFormat::Litchi => &[Takeoff, Ground],
            ExportFormat::Kml => &[Ellipsoid, Ground],
            ExportFormat::Usd | ExportFormat::Gltf => &[],
        }
    }

    /// Whether it writes one file per drone (`OUT-d<k>.<ext>` for several).
    pub fn per_drone(self) -> bool {
        matches!(self, ExportFormat::QgcPlan | ExportFormat::Litchi | ExportFormat::Wpml)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_format_is_found_by_its_name() {
        for f in ExportFormat::ALL {
            assert_eq!(ExportFormat::from_name(f.name()), Some(f));
        }
        assert_eq!(ExportFormat::from_name("qgc"), None);
    }

    #[test]
    fn formats_with_altitudes_are_the_geo_ones_and_csv_json() {
        for f in ExportFormat::ALL {
            let geo_or_samples = f.needs_geo() || matches!(f, ExportFormat::Csv | ExportFormat::Json);
            assert_eq!(!f.altitudes().is_empty(), geo_or_samples, "{f:?}");
        }
    }
}
