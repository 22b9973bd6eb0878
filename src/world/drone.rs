//! Camera drones: start pose, pinhole camera on a tilted mount, motion limits.

use glam::DVec2;

use super::check;
use crate::error::{Error, Result};

/// A drone pose: position in metres, yaw in radians (0 = +x, counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DronePose {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Altitude above the ground (z = 0) in metres.
    pub z: f64,
    /// Heading in radians, 0 along +x, counter-clockwise positive.
    pub yaw: f64,
}

impl DronePose {
    /// A pose from its parts.
    pub const fn new(x: f64, y: f64, z: f64, yaw: f64) -> Self {
        DronePose { x, y, z, yaw }
    }
}

/// A pinhole camera on a mount tilted about the drone's right axis.
///
/// At `tilt = 0` the camera looks straight down with the top of the image
/// towards the drone's heading; `tilt` raises the optical axis towards the
/// heading, so `tilt = pi/2` looks at the horizon and the corpus's 1.4 rad
/// looks about 10 degrees below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Focal length in pixels.
    pub focal_px: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Principal point in pixels from the top-left corner; the image centre
    /// when built with [`Camera::new`].
    pub principal_point: DVec2,
    /// Mount tilt from straight down, radians, within `[0, pi]`.
    pub tilt: f64,
}

/// Largest accepted image side in pixels.
pub const MAX_IMAGE_SIDE: u32 = 1 << 16;

impl Camera {
    /// A camera with the principal point at the image centre.
    pub fn new(focal_px: f64, width: u32, height: u32, tilt: f64) -> Self {
        Camera { focal_px, width, height, principal_point: DVec2::new(width as f64 / 2.0, height as f64 / 2.0), tilt }
    }

    /// Vertical field of view in radians (for a centred principal point).
    pub fn vertical_fov(&self) -> f64 {
        2.0 * (self.height as f64 / (2.0 * self.focal_px)).atan()
    }

    /// Horizontal field of view in radians (for a centred principal point).
    pub fn horizontal_fov(&self) -> f64 {
        2.0 * (self.width as f64 / (2.0 * self.focal_px)).atan()
    }

    pub(crate) fn validate(&self) -> Result<()> {
        check::positive("focal_px", self.focal_px)?;
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(Error::invalid(name, v, format!("must be within 1..={MAX_IMAGE_SIDE} pixels")));
            }
        }
        check::in_range("principal_point[0]", self.principal_point.x, 0.0, self.width as f64)?;
        check::in_range("principal_point[1]", self.principal_point.y, 0.0, self.height as f64)?;
        check::in_range("tilt", self.tilt, 0.0, std::f64::consts::PI)?;
        Ok(())
    }
}

/// The acceleration limit of a drone whose scenario states none, m/s^2: a
/// gentle figure for a camera drone carrying a gimbal (racing and consumer
/// quadrotors reach 5 to 10 m/s^2; a smooth shot wants far less).
pub const DEFAULT_MAX_ACCELERATION: f64 = 3.0;

/// The yaw acceleration limit of a drone whose scenario states none,
/// rad/s^2 (about 115 degrees/s^2): a camera drone's pan that starts and
/// stops without a jolt in the picture. The dynamic lattice
/// ([`super::MotionModel::Dynamic`]) turns within it.
pub const DEFAULT_MAX_YAW_ACCELERATION: f64 = 2.0;

/// Motion limits. The `limits` lattice derives its action set from the
/// speed and yaw rate (thesis eq. 3.1); the dynamic lattice
/// ([`super::MotionModel::Dynamic`]) plans within all four; the smoothing
/// of lattice plans into flyable trajectories (`flight::smooth`) keeps
/// them within speed, acceleration and yaw rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Maximum speed in m/s (the smoothed path's 3D speed; plans keep their
    /// altitude, so it is the horizontal speed).
    pub max_speed: f64,
    /// Maximum yaw rate in rad/s.
    pub max_yaw_rate: f64,
    /// Maximum acceleration in m/s^2 (3D); [`DEFAULT_MAX_ACCELERATION`]
    /// unless the scenario states one. The `limits` and `one_cell`
    /// lattices ignore it (their paths have no acceleration to speak of
    /// until they are smoothed); the dynamic lattice plans within it.
    pub max_acceleration: f64,
    /// Maximum yaw acceleration in rad/s^2;
    /// [`DEFAULT_MAX_YAW_ACCELERATION`] unless the scenario states one.
    /// Only the dynamic lattice uses it.
    pub max_yaw_acceleration: f64,
}

/// A camera drone's limits where nothing states them (a glTF scene's
/// camera, a formation without world drones): 2 m/s, 0.8 rad/s and the
/// default accelerations.
pub const DEFAULT_LIMITS: MotionLimits = MotionLimits::new(2.0, 0.8);

impl MotionLimits {
    /// Speed and yaw-rate limits, with the default acceleration limit.
    pub const fn new(max_speed: f64, max_yaw_rate: f64) -> Self {
        MotionLimits {
            max_speed,
            max_yaw_rate,
            max_acceleration: DEFAULT_MAX_ACCELERATION,
            max_yaw_acceleration: DEFAULT_MAX_YAW_ACCELERATION,
        }
    }

    /// These limits with `max_acceleration` instead.
    pub const fn with_acceleration(self, max_acceleration: f64) -> Self {
        MotionLimits { max_acceleration, ..self }
    }

    /// These limits with `max_yaw_acceleration` instead.
    pub const fn with_yaw_acceleration(self, max_yaw_acceleration: f64) -> Self {
        MotionLimits { max_yaw_acceleration, ..self }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        check::non_negative("max_speed", self.max_speed)?;
        check::non_negative("max_yaw_rate", self.max_yaw_rate)?;
        check::positive("max_acceleration", self.max_acceleration)?;
        check::positive("max_yaw_acceleration", self.max_yaw_acceleration)?;
        Ok(())
    }
}

/// A camera drone.
#[derive(Debug, Clone, PartialEq)]
pub struct Drone {
    /// Display name.
    pub name: String,
    /// Pose at t = 0; the altitude `z` is kept for the whole plan.
    pub start: DronePose,
    /// The camera.
    pub camera: Camera,
    /// Motion limits.
    pub limits: MotionLimits,
    /// Radius (metres) that must stay clear of other drones and actors.
    pub safety_radius: f64,
}
