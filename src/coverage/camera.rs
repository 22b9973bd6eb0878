//! The pinhole camera of a drone at a pose, at a render scale.

use glam::{DVec2, DVec3};

use crate::world::{Camera, DronePose};

/// Default near plane, metres: closer geometry is clipped.
pub const DEFAULT_NEAR: f64 = 0.05;
/// Default far plane, metres.
pub const DEFAULT_FAR: f64 = 1000.0;

/// A camera placed in the world, ready to project: axes in world
/// coordinates, intrinsics at the render scale.
///
/// Camera frame: x to the image's right, y to the image's bottom, z along the
/// optical axis (a right-handed frame, as in computer vision). At tilt 0 the
/// optical axis points straight down and the image's top towards the drone's
/// heading; the tilt turns it about the drone's right axis towards the heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Optical centre in the world.
    pub eye: DVec3,
    /// World direction of the image's +x (right).
    pub right: DVec3,
    /// World direction of the image's +y (down).
    pub down: DVec3,
    /// World direction of the optical axis.
    pub forward: DVec3,
    /// Focal length in render pixels.
    pub focal: f64,
    /// Principal point in render pixels.
    pub principal: DVec2,
    /// Render image width in pixels.
    pub width: u32,
    /// Render image height in pixels.
    pub height: u32,
    /// Near plane distance along the optical axis, metres.
    pub near: f64,
    /// Far plane distance, metres.
    pub far: f64,
    /// Full-resolution pixels per render pixel (about `1 / scale^2`).
    pub pixel_weight: f64,
}

impl View {
    /// The view of `camera` on a drone at `pose`, rendered at `scale` (in (0, 1]).
    pub fn new(camera: &Camera, pose: &DronePose, scale: f64, near: f64, far: f64) -> View {
        let (s, c) = pose.yaw.sin_cos();
        let heading = DVec3::new(c, s, 0.0);
        let right = DVec3::new(s, -c, 0.0);
        let (st, ct) = camera.tilt.sin_cos();
        let forward = heading * st - DVec3::Z * ct;
        let down = -heading * ct - DVec3::Z * st;
        let width = ((camera.width as f64 * scale).round() as u32).max(1);
        let height = ((camera.height as f64 * scale).round() as u32).max(1);
        View {
            eye: DVec3::new(pose.x, pose.y, pose.z),
            right,
            down,
            forward,
            focal: camera.focal_px * scale,
            principal: camera.principal_point * scale,
            width,
            height,
            near,
            far,
            // The full-resolution area a render pixel stands for: exactly 100
            // for the reference's 400 x 300 renders of 4000 x 3000 cameras.
            pixel_weight: (camera.width as f64 * camera.height as f64) / (width as f64 * height as f64),
        }
    }

    /// A world point in camera coordinates.
    #[inline]
    pub fn to_camera(&self, p: DVec3) -> DVec3 {
        let d = p - self.eye;
        DVec3::new(d.dot(self.right), d.dot(self.down), d.dot(self.forward))
    }

    /// A camera-frame point (z > 0) on the image, in render pixels.
    #[inline]
    pub fn project(&self, pc: DVec3) -> DVec2 {
        let inv = 1.0 / pc.z;
        DVec2::new(self.focal * pc.x * inv + self.principal.x, self.focal * pc.y * inv + self.principal.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn axes_follow_yaw_and_tilt() {
        let cam = Camera::new(100.0, 200, 100, 0.0);
        let v = View::new(&cam, &DronePose::new(0.0, 0.0, 5.0, 0.0), 1.0, 0.1, 100.0);
        assert!((v.forward - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        // Looking down with the heading (+x) at the image's top.
        let ahead = v.project(v.to_camera(DVec3::new(1.0, 0.0, 0.0)));
        assert!(ahead.y < 50.0 && (ahead.x - 100.0).abs() < 1e-9);
        // The drone's right (-y for yaw 0) is the image's right.
        let right = v.project(v.to_camera(DVec3::new(0.0, -1.0, 0.0)));
        assert!(right.x > 100.0);
        // Right-handed camera frame.
        assert!((v.right.cross(v.down) - v.forward).length() < 1e-12);
        // Tilt pi/2 looks at the horizon along the heading; yaw pi/2 along +y.
        let h = View::new(
            &Camera::new(100.0, 200, 100, FRAC_PI_2),
            &DronePose::new(0.0, 0.0, 5.0, FRAC_PI_2),
            0.5,
            0.1,
            100.0,
        );
        assert!((h.forward - DVec3::Y).length() < 1e-12);
        assert!((h.down + DVec3::Z).length() < 1e-12);
        assert_eq!((h.width, h.height, h.focal, h.pixel_weight), (100, 50, 50.0, 4.0));
    }
}
