//! What a written altitude is measured from (`vp4d export --altitude`).
//!
//! Mission tools disagree on what "altitude" means, and a waypoint flown in
//! the wrong reference is metres off, or in a roof. Every writer that puts
//! altitudes on the Earth takes a [`GeoFrame`]: the geo origin, the
//! reference ([`AltitudeReference`]) and the height map that `ground`
//! measures from. For a sample at local `(x, y, z)`:
//!
//! - `takeoff`: above the take-off point, the ground point below the
//!   drone's first sample (local `z = 0` there);
//! - `ellipsoid`: the point's geodetic altitude, in the datum of
//!   `geo.altitude` (above the WGS84 ellipsoid, vp4d's convention; see
//!   [`crate::world::geo`]);
//! - `ground`: above the height map under the sample (its cell's height;
//!   0 outside the map).
//!
//! Each is the difference of geodetic altitudes along the local vertical, so
//! a waypoint lies exactly on its sample whatever the reference: above
//! take-off equals `z` up to the Earth's curvature between the first sample
//! and this one (`d^2 / 2R`, 7.8 cm at 1 km), above ground equals
//! `z - h(x, y)` to the nanometre.

use glam::DVec3;

use crate::flight::smooth::Sample;
use crate::world::{GeoOrigin, Geodetic, HeightMap};

/// What altitudes are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AltitudeReference {
    /// Above the take-off point (the ground below the first sample).
    Takeoff,
    /// Geodetic altitude: above the WGS84 ellipsoid.
    Ellipsoid,
    /// Above the height map under the drone.
    Ground,
}

impl AltitudeReference {
    /// Every reference.
    pub const ALL: [AltitudeReference; 3] =
        [AltitudeReference::Takeoff, AltitudeReference::Ellipsoid, AltitudeReference::Ground];

    /// The name a user gives (`--altitude`).
    pub fn name(self) -> &'static str {
        match self {
            AltitudeReference::Takeoff => "takeoff",
            AltitudeReference::Ellipsoid => "ellipsoid",
            AltitudeReference::Ground => "ground",
        }
    }

    /// The reference of a name, if it is one.
    pub fn from_name(name: &str) -> Option<AltitudeReference> {
        AltitudeReference::ALL.into_iter().find(|r| r.name() == name)
    }
}

/// Where a writer puts samples on the Earth, and what it measures their
/// altitudes from.
#[derive(Debug, Clone, Copy)]
pub struct GeoFrame<'a> {
    /// The local frame's WGS84 origin.
    pub origin: &'a GeoOrigin,
    /// What altitudes are measured from.
    pub altitude: AltitudeReference,
    /// The ground of [`AltitudeReference::Ground`]; `None`: flat at `z = 0`.
    pub ground: Option<&'a HeightMap>,
}

impl<'a> GeoFrame<'a> {
    /// A frame at `origin` measuring in `altitude`, over flat ground.
    pub fn new(origin: &'a GeoOrigin, altitude: AltitudeReference) -> Self {
        GeoFrame { origin, altitude, ground: None }
    }

    /// The same frame measuring from the height map `ground`.
    pub fn over(self, ground: &'a HeightMap) -> Self {
        GeoFrame { ground: Some(ground), ..self }
    }

    /// The geodetic position of a sample.
    pub fn geodetic(&self, s: &Sample) -> Geodetic {
        self.origin.to_geodetic(DVec3::new(s.x, s.y, s.z))
    }

    /// The take-off point of a drone whose first sample is `first`: the
    /// ground below it (local `z = 0`).
    pub fn take_off(&self, first: &Sample) -> Geodetic {
        self.origin.to_geodetic(DVec3::new(first.x, first.y, 0.0))
    }

    /// The height of the ground under `(x, y)`: its height-map cell's, 0
    /// outside the map or without one.
    pub fn ground_height(&self, x: f64, y: f64) -> f64 {
        self.ground.and_then(|m| m.cell_at(x, y).map(|(i, j)| m.height(i, j))).unwrap_or(0.0)
    }

    /// The altitude of sample `s`, of a drone whose first sample is
    /// `first`, in this frame's reference.
    pub fn altitude_of(&self, first: &Sample, s: &Sample) -> f64 {
        self.altimeter(first).place(s).1
    }

    /// The altimeter of a drone whose first sample is `first`: its
    /// take-off point found once for all its samples.
    pub fn altimeter(&self, first: &Sample) -> Altimeter<'_, 'a> {
        Altimeter { frame: self, take_off: self.take_off(first) }
    }
}

/// One drone's altitudes in a [`GeoFrame`] ([`GeoFrame::altimeter`]).
#[derive(Debug, Clone, Copy)]
pub struct Altimeter<'f, 'a> {
    frame: &'f GeoFrame<'a>,
    take_off: Geodetic,
}

impl Altimeter<'_, '_> {
    /// The drone's take-off point ([`GeoFrame::take_off`]).
    pub fn take_off(&self) -> Geodetic {
        self.take_off
    }

    /// A sample's geodetic position and its altitude in the frame's
    /// reference.
    pub fn place(&self, s: &Sample) -> (Geodetic, f64) {
        let f = self.frame;
        let g = f.geodetic(s);
        let altitude = match f.altitude {
            AltitudeReference::Ellipsoid => g.altitude,
            AltitudeReference::Takeoff => g.altitude - self.take_off.altitude,
            AltitudeReference::Ground => {
                let below = f.origin.to_geodetic(DVec3::new(s.x, s.y, f.ground_height(s.x, s.y)));
                g.altitude - below.altitude
            }
        };
        (g, altitude)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn sample(x: f64, y: f64, z: f64) -> Sample {
        Sample { x, y, z, ..Sample::default() }
    }

    #[test]
    fn every_reference_is_found_by_its_name() {
        for r in AltitudeReference::ALL {
            assert_eq!(AltitudeReference::from_name(r.name()), Some(r));
        }
        assert_eq!(AltitudeReference::from_name("agl"), None);
    }

    #[test]
    fn references_differ_by_the_origin_and_the_ground_under_the_sample() {
        let origin = GeoOrigin { latitude: 47.3, longitude: 8.5, altitude: 431.0, heading: 30.0 };
        // 4 x 4 cells of 2 m; cell (1, 2) is a 7 m roof.
        let mut h = vec![0.0; 16];
        h[4 + 2] = 7.0; // height(i, j) is heights[i * ny + j]
        let map = HeightMap::new(4, 4, 2.0, DVec2::ZERO, h).unwrap();
        let first = sample(1.0, 1.0, 12.0);
        let on_roof = sample(3.0, 5.0, 20.0);
        let off_map = sample(30.0, -4.0, 15.0);
        let at = |r| GeoFrame::new(&origin, r).over(&map);
        // Close to the origin the Earth's curvature is below a micrometre.
        for (s, ground) in [(&first, 0.0), (&on_roof, 7.0), (&off_map, 0.0)] {
            let ell = at(AltitudeReference::Ellipsoid).altitude_of(&first, s);
            assert!((ell - (431.0 + s.z)).abs() < 1e-4, "{ell}");
            let take_off = at(AltitudeReference::Takeoff).altitude_of(&first, s);
            assert!((take_off - s.z).abs() < 1e-4, "{take_off}");
            let above = at(AltitudeReference::Ground).altitude_of(&first, s);
            assert!((above - (s.z - ground)).abs() < 1e-9, "{above} vs {}", s.z - ground);
        }
        // Without a map the ground is z = 0.
        let flat = GeoFrame::new(&origin, AltitudeReference::Ground);
        assert!((flat.altitude_of(&first, &on_roof) - 20.0).abs() < 1e-9);
    }
}
