// Shared by raster.wgsl and footprint.wgsl (prepended to each on load): a
// view's camera in the world, as src/coverage/gpu.rs writes it, and the
// pixel rays both paths cast.

struct Camera {
    eye: vec4<f32>,
    right: vec4<f32>,
    down: vec4<f32>,
    forward: vec4<f32>,
    // focal, cx, cy (render pixels), near plane.
    intrinsics: vec4<f32>,
    // far plane, depth scale k, k / far, occluder depth factor.
    depth: vec4<f32>,
    // tile origin in the atlas (pixels; raster path), time step (u32 bits), unused.
    tile: vec4<f32>,
}

// The ray through image point (u, v) (render pixels), unit length along the
// optical axis, so that a point at camera depth z is eye + z * ray.
fn pixel_ray(c: Camera, u: f32, v: f32) -> vec3<f32> {
    let f = c.intrinsics.x;
    return c.forward.xyz + c.right.xyz * ((u - c.intrinsics.y) / f) + c.down.xyz * ((v - c.intrinsics.z) / f);
}

// 1 / z where the ray meets the plane n . p = d (plane = (n, d)).
fn inverse_depth(plane: vec4<f32>, eye: vec3<f32>, ray: vec3<f32>) -> f32 {
    return dot(plane.xyz, ray) / (plane.w - dot(plane.xyz, eye));
}
