//! A pinhole camera written out independently of vp4d's camera code, for
//! the oracles of the coverage tests: projecting points (analytic areas)
//! and casting rays through pixel centres.

use glam::{DVec2, DVec3};
use vp4d::world::{Camera, DronePose};

/// The camera frame of `cam` at `pose`, at render scale `scale`.
pub struct Pinhole {
    /// Centre of projection.
    pub eye: DVec3,
    /// Image +x in the world.
    pub right: DVec3,
    /// Image +y (down) in the world.
    pub down: DVec3,
    /// The optical axis.
    pub forward: DVec3,
    /// Focal length, render pixels.
    pub f: f64,
    /// Principal point, render pixels.
    pub c: DVec2,
    /// Render image width, pixels.
    pub w: usize,
    /// Render image height, pixels.
    pub h: usize,
}

impl Pinhole {
    /// The frame: at tilt 0 the camera looks straight down with the image's
    /// top towards the heading; tilt raises the axis towards the heading.
    pub fn new(cam: &Camera, pose: &DronePose, scale: f64) -> Pinhole {
        let (sy, cy) = pose.yaw.sin_cos();
        let (st, ct) = cam.tilt.sin_cos();
        let forward = DVec3::new(cy * st, sy * st, -ct);
        let right = DVec3::new(sy, -cy, 0.0);
        Pinhole {
            eye: DVec3::new(pose.x, pose.y, pose.z),
            right,
            down: forward.cross(right),
            forward,
            f: cam.focal_px * scale,
            c: cam.principal_point * scale,
            w: (cam.width as f64 * scale).round() as usize,
            h: (cam.height as f64 * scale).round() as usize,
        }
    }

    /// Where `p` (in front of the camera) lands in the image, render pixels.
    pub fn project(&self, p: DVec3) -> DVec2 {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        assert!(z > 0.1, "oracle poses keep the geometry in front of the camera");
        DVec2::new(self.f * d.dot(self.right) / z + self.c.x, self.f * d.dot(self.down) / z + self.c.y)
    }

    /// The ray through pixel (i, j)'s centre, scaled so that its component
    /// along the optical axis is 1 (a hit's parameter is its depth).
    pub fn dir(&self, i: usize, j: usize) -> DVec3 {
        let u = (i as f64 + 0.5 - self.c.x) / self.f;
        let v = (j as f64 + 0.5 - self.c.y) / self.f;
        self.forward + self.right * u + self.down * v
    }
}

/// How far outside a triangle (in barycentric terms) a ray may pass and
/// still count as a hit to [`ray_triangle`]: a hit this close to an edge is
/// too close to call, and the oracles mark it so.
pub const EDGE: f64 = 1e-9;

/// Möller–Trumbore: the ray parameter of the hit of `o + s d` on triangle
/// `t` and the smallest of its three barycentric coordinates (negative:
/// just outside, down to `-EDGE`; near zero: too close to an edge to call).
pub fn ray_triangle(o: DVec3, d: DVec3, t: &[DVec3; 3]) -> Option<(f64, f64)> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = o - t[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let min = u.min(v).min(1.0 - u - v);
    (min >= -EDGE).then(|| (e2.dot(q) / det, min))
}
