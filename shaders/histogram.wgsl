// Histogram pass of the GPU backend: turns the face ids of a round's atlas
// layers into per-view, per-face pixel counts. Background and occluder
// pixels, most of every image, return before touching an atomic.

struct Params {
    // Tile size in pixels (the largest view of the batch).
    tile: vec2<u32>,
    // Tiles per atlas row, and per layer.
    cols: u32,
    per_layer: u32,
    // Faces per view.
    faces: u32,
    // Batch index of the round's first view, and the batch's view count.
    first_view: u32,
    views: u32,
    pad: u32,
}

@group(0) @binding(0) var ids: texture_2d_array<u32>;
@group(0) @binding(1) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(2) var<uniform> params: Params;

@compute @workgroup_size(16, 16, 1)
fn histogram(@builtin(global_invocation_id) g: vec3<u32>) {
    let size = textureDimensions(ids);
    if g.x >= size.x || g.y >= size.y {
        return;
    }
    let id = textureLoad(ids, g.xy, g.z, 0).x;
    if id < 2u {
        return;
    }
    let tile = (g.y / params.tile.y) * params.cols + g.x / params.tile.x;
    let view = params.first_view + g.z * params.per_layer + tile;
    if view >= params.views || id - 2u >= params.faces {
        return;
    }
    atomicAdd(&counts[view * params.faces + (id - 2u)], 1u);
}
