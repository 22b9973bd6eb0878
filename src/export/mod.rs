//! Plans and flights written for other programs: the plan as JSON
//! (`vp4d-plan/1`, and its trajectories read back; [`plan_json`]) and the
//! flown samples as CSV, JSON, QGroundControl missions and KML
//! ([`samples`]), and as a USD stage ([`usd`]) or glTF ([`gltf`]) of
//! cameras, in the colours of
//! [`palette`], which the CLI's pictures use too. Pure functions from values to text: nothing here reads or
//! writes files, and nothing plans.

pub mod gltf;
pub mod palette;
pub mod plan_json;
pub mod samples;
pub mod usd;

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
}

impl ExportFormat {
    /// Every format.
    pub const ALL: [ExportFormat; 7] = [
        ExportFormat::Csv,
        ExportFormat::Json,
        ExportFormat::QgcPlan,
        ExportFormat::Kml,
        ExportFormat::Usd,
        ExportFormat::Gltf,
        ExportFormat::Litchi,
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
        }
    }

    /// The format of a name, if it is one.
    pub fn from_name(name: &str) -> Option<ExportFormat> {
        ExportFormat::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether it is written in WGS84 coordinates, so needs a geo origin.
    pub fn needs_geo(self) -> bool {
        matches!(self, ExportFormat::QgcPlan | ExportFormat::Kml | ExportFormat::Litchi)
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
}
