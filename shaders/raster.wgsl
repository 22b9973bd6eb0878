// Face-id pass of the GPU backend: draws height-map boxes, set-mesh
// triangles (two-sided: their pipeline does not cull) and actor triangles
// of one time step into a view's tile of an atlas layer, writing the
// nearest surface's id (0 background, 1 occluder, 2 + global face).
//
// Depth is reversed (larger is nearer) and affine in 1 / z, the CPU
// renderer's visibility key, with the near and far planes at 1 and 0. The
// fragment's depth comes from its surface's plane and the pixel's ray, not
// from interpolation, so that coplanar surfaces (two actors' tops at one
// height) tie exactly, and the first drawn (occluders, then lower face ids)
// wins as on the CPU. Camera, pixel_ray, inverse_depth: camera.wgsl.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) id: u32,
    // The surface's plane in the world: n . p = d.
    @location(2) plane: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
    @location(1) @interpolate(flat) plane: vec4<f32>,
    @location(2) @interpolate(flat) view: u32,
}

// Rows of every view's world-to-clip matrix: view k is rows[4k .. 4k + 3].
// The instance index is the view's index in the batch.
@group(0) @binding(0) var<storage, read> rows: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> cameras: array<Camera>;

@vertex
fn vs_main(v: VertexIn, @builtin(instance_index) view: u32) -> VertexOut {
    let p = vec4<f32>(v.position, 1.0);
    let b = 4u * view;
    var out: VertexOut;
    out.clip = vec4<f32>(dot(rows[b], p), dot(rows[b + 1u], p), dot(rows[b + 2u], p), dot(rows[b + 3u], p));
    out.id = v.id;
    out.plane = v.plane;
    out.view = view;
    return out;
}

struct FragmentOut {
    @location(0) id: u32,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_main(in: VertexOut) -> FragmentOut {
    let c = cameras[in.view];
    // The pixel centre relative to the view's tile.
    let uv = in.clip.xy - c.tile.xy;
    let inv_z = inverse_depth(in.plane, c.eye.xyz, pixel_ray(c, uv.x, uv.y));
    var depth = c.depth.y * inv_z - c.depth.z;
    if in.id == 1u {
        // Occluders (boxes and set triangles alike) win near-ties with
        // actors (a face lying on a wall).
        depth = depth * c.depth.w;
    }
    var out: FragmentOut;
    out.id = in.id;
    out.depth = clamp(depth, 0.0, 1.0);
    return out;
}
