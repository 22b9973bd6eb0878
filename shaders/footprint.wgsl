// Compute-only path of the GPU backend: no rasteriser. One invocation per
// pixel of the 8 x 8 tiles that the host found under some actor's projected
// bounds: the pixel's ray is tested against the triangles of those actors at
// the view's step (nearest wins, ties to the lower face id), then marched
// through the height map up to that hit; a box face on the way hides it,
// and so does any set-mesh triangle (two-sided) the ray meets between the
// near plane and the hit, found through a bounding volume hierarchy.
// Visible hits are counted per view and face. Camera, pixel_ray: camera.wgsl.

struct Triangle {
    // Vertices; a.w holds the global face id's bits.
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    // Outward plane n . p = d.
    plane: vec4<f32>,
}

struct Params {
    // Map: cells nx x ny of size cell, origin (ox, oy).
    nx: u32,
    ny: u32,
    faces: u32,
    tiles: u32,
    origin: vec2<f32>,
    cell: f32,
    // Tiles per dispatch row (the dispatch is 2D past 65535 workgroups).
    row: u32,
    actors: u32,
    // Nodes of the set triangles' hierarchy (0: no set meshes).
    set_nodes: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> cameras: array<Camera>;
// Per tile: view, its corner (x0 | y0 << 16), the footprint's exclusive
// corner (x1 | y1 << 16), and the actors to test (bit a: actor a; bit 31:
// actors 31 and up).
@group(0) @binding(1) var<storage, read> tiles: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> triangles: array<Triangle>;
// Per step and actor (step * actors + actor): first triangle, count.
@group(0) @binding(3) var<storage, read> ranges: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read> heights: array<f32>;
@group(0) @binding(5) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(6) var<uniform> params: Params;

// The set triangles' bounding volume hierarchy (src/coverage/gpu.rs, `Bvh`):
// lo.w and hi.w hold u32 bits a and count; a leaf (count > 0) holds set
// triangles a .. a + count, an inner node has children i + 1 and a.
struct Node {
    lo: vec4<f32>,
    hi: vec4<f32>,
}

@group(0) @binding(7) var<storage, read> nodes: array<Node>;
// In leaf order; the planes' orientation is the file's winding, which only
// tells the two sides apart.
@group(0) @binding(8) var<storage, read> set_triangles: array<Triangle>;

// Edge test of the ray against edge p -> q (eye-relative), with the CPU
// rasteriser's rule for a ray exactly on an edge: the endpoints in a
// canonical order, so that the two triangles sharing an edge compute exact
// negatives and exactly one of them takes the ray.
fn edge_inside(p: vec3<f32>, q: vec3<f32>, ray: vec3<f32>) -> bool {
    let swap = p.x > q.x || (p.x == q.x && (p.y > q.y || (p.y == q.y && p.z > q.z)));
    let lo = select(p, q, swap);
    let hi = select(q, p, swap);
    let v = dot(cross(hi, lo), ray);
    let e = select(v, -v, swap);
    return e > 0.0 || (e == 0.0 && !swap);
}

// The edge test of a two-sided triangle: `front` when the camera sees the
// side its winding makes the front. Seen from behind, the inside is where
// the wound edge functions are negative, and the tie rule turns with them,
// so that two triangles sharing an edge from opposite sides on the image
// still take a ray on it exactly once, whatever their windings.
fn edge_inside_two_sided(p: vec3<f32>, q: vec3<f32>, ray: vec3<f32>, front: bool) -> bool {
    let swap = p.x > q.x || (p.x == q.x && (p.y > q.y || (p.y == q.y && p.z > q.z)));
    let lo = select(p, q, swap);
    let hi = select(q, p, swap);
    let v = dot(cross(hi, lo), ray);
    let flip = swap != !front;
    let e = select(v, -v, flip);
    return e > 0.0 || (e == 0.0 && !flip);
}

// Whether the ray meets set triangle `tri` at a camera depth in
// [near, t_max], from either side.
fn set_triangle_blocks(tri: Triangle, eye: vec3<f32>, ray: vec3<f32>, near: f32, t_max: f32) -> bool {
    let n = tri.plane.xyz;
    let a = tri.a.xyz - eye;
    // Eye-relative, which keeps precision far from the world's origin.
    let height = dot(n, a);
    if height == 0.0 {
        return false; // edge-on, or degenerate (zero normal): covers no pixel
    }
    let w = dot(n, ray) / height; // 1 / z; negative: behind the eye
    if w * near > 1.0 || w * t_max < 1.0 {
        return false;
    }
    let front = height < 0.0;
    let b = tri.b.xyz - eye;
    let c = tri.c.xyz - eye;
    return edge_inside_two_sided(a, b, ray, front) && edge_inside_two_sided(b, c, ray, front)
        && edge_inside_two_sided(c, a, ray, front);
}

// Whether any set triangle meets the ray at a camera depth in [near, t_max]
// (an any-hit walk of the hierarchy; the host bounds its depth by 30).
fn set_hides(eye: vec3<f32>, ray: vec3<f32>, near: f32, t_max: f32) -> bool {
    if params.set_nodes == 0u {
        return false;
    }
    // Reciprocals kept finite: an axis the ray does not move along gives
    // slab distances of +-1e30 or more, which reject or pass the slab as
    // infinities would (WGSL leaves infinities to the implementation).
    var inv: vec3<f32>;
    for (var k = 0; k < 3; k++) {
        let d = ray[k];
        inv[k] = 1.0 / select(d, select(-1e-30, 1e-30, d >= 0.0), abs(d) < 1e-30);
    }
    var stack: array<u32, 32>;
    var sp = 1u;
    stack[0] = 0u;
    while sp > 0u {
        sp -= 1u;
        let i = stack[sp];
        let node = nodes[i];
        let t0 = (node.lo.xyz - eye) * inv;
        let t1 = (node.hi.xyz - eye) * inv;
        let lo = min(t0, t1);
        let hi = max(t0, t1);
        let enter = max(max(lo.x, lo.y), lo.z);
        let exit = min(min(hi.x, hi.y), hi.z);
        if enter > exit || exit < near || enter > t_max {
            continue;
        }
        let a = bitcast<u32>(node.lo.w);
        let count = bitcast<u32>(node.hi.w);
        if count == 0u {
            stack[sp] = a;
            stack[sp + 1u] = i + 1u;
            sp += 2u;
        } else {
            for (var k = a; k < a + count; k++) {
                if set_triangle_blocks(set_triangles[k], eye, ray, near, t_max) {
                    return true;
                }
            }
        }
    }
    return false;
}

// Where the ray first meets the surface of the box [lo, hi] at or beyond
// the near plane (camera depth), or a huge value when it does not. The CPU
// renderer draws a box as its camera-facing faces, and every face when the
// eye is within near of it (on its boundary, or near enough for the near
// plane to cut a front face away): so a box occludes from where the ray
// enters it, or, when that is nearer than the near plane, from where it
// leaves it.
fn box_surface(eye: vec3<f32>, ray: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>, near: f32) -> f32 {
    var enter = -1e30;
    var exit = 1e30;
    for (var a = 0; a < 3; a++) {
        if ray[a] == 0.0 {
            if eye[a] < lo[a] || eye[a] > hi[a] {
                return 1e30;
            }
        } else {
            let t0 = (lo[a] - eye[a]) / ray[a];
            let t1 = (hi[a] - eye[a]) / ray[a];
            enter = max(enter, min(t0, t1));
            exit = min(exit, max(t0, t1));
        }
    }
    if enter > exit {
        return 1e30;
    }
    return select(exit, enter, enter >= near);
}

@compute @workgroup_size(8, 8, 1)
fn footprint(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_id) l: vec3<u32>) {
    let index = wg.y * params.row + wg.x;
    if index >= params.tiles {
        return;
    }
    let tile = tiles[index];
    let x = (tile.y & 0xffffu) + l.x;
    let y = (tile.y >> 16u) + l.y;
    if x >= (tile.z & 0xffffu) || y >= (tile.z >> 16u) {
        return;
    }
    let c = cameras[tile.x];
    let near = c.intrinsics.w;
    let far = c.depth.x;
    let ray = pixel_ray(c, f32(x) + 0.5, f32(y) + 0.5);
    let eye = c.eye.xyz;

    // Nearest actor triangle the ray hits within [near, far].
    let base = bitcast<u32>(c.tile.z) * params.actors;
    var best_w = 0.0;
    var best_face = 0xffffffffu;
    var mask = tile.w;
    while mask != 0u {
        let bit = firstTrailingBit(mask);
        mask &= mask - 1u;
        var last = bit;
        if bit == 31u {
            last = params.actors - 1u;
        }
        for (var actor = bit; actor <= last; actor++) {
            let r = ranges[base + actor];
            for (var k = r.x; k < r.x + r.y; k++) {
                let tri = triangles[k];
                let n = tri.plane.xyz;
                let height = tri.plane.w - dot(n, eye);
                if height >= 0.0 {
                    continue; // seen from behind or edge-on
                }
                let a = tri.a.xyz - eye;
                let b = tri.b.xyz - eye;
                let cc = tri.c.xyz - eye;
                if !(edge_inside(a, b, ray) && edge_inside(b, cc, ray) && edge_inside(cc, a, ray)) {
                    continue;
                }
                let w = dot(n, ray) / height; // 1 / z
                if w * near > 1.0 || w * far < 1.0 {
                    continue;
                }
                let face = bitcast<u32>(tri.a.w);
                if w > best_w || (w == best_w && face < best_face) {
                    best_w = w;
                    best_face = face;
                }
            }
        }
    }
    if best_face == 0xffffffffu {
        return;
    }
    // A box reaching the hit within a hair still hides it: equal depths go
    // to occluders on the CPU (an actor face lying on a wall).
    let t_hit = (1.0 / best_w) * (1.0 + 1.0 / 1048576.0);

    // March the map's cells from the near plane to the hit (2D DDA on the
    // ray's ground track); any box the segment passes through hides it.
    let t_start = near;
    let p0 = eye + ray * t_start;
    let g = params.cell;
    var i = i32(floor((p0.x - params.origin.x) / g));
    var j = i32(floor((p0.y - params.origin.y) / g));
    let sx = select(-1, 1, ray.x > 0.0);
    let sy = select(-1, 1, ray.y > 0.0);
    // Camera depth at which the track crosses the next x and y cell lines.
    let inv_x = select(1e30, 1.0 / ray.x, ray.x != 0.0);
    let inv_y = select(1e30, 1.0 / ray.y, ray.y != 0.0);
    let next_x = params.origin.x + f32(i + select(0, 1, ray.x > 0.0)) * g;
    let next_y = params.origin.y + f32(j + select(0, 1, ray.y > 0.0)) * g;
    var tx = select(1e30, (next_x - eye.x) * inv_x, ray.x != 0.0);
    var ty = select(1e30, (next_y - eye.y) * inv_y, ray.y != 0.0);
    let dtx = select(1e30, g * abs(inv_x), ray.x != 0.0);
    let dty = select(1e30, g * abs(inv_y), ray.y != 0.0);
    let nx = i32(params.nx);
    let ny = i32(params.ny);
    for (var guard = 0u; guard < 4096u; guard++) {
        if i >= 0 && j >= 0 && i < nx && j < ny {
            let h = heights[u32(i) * params.ny + u32(j)];
            if h > 0.0 {
                let lo = vec3<f32>(params.origin.x + f32(i) * g, params.origin.y + f32(j) * g, 0.0);
                let t = box_surface(eye, ray, lo, vec3<f32>(lo.x + g, lo.y + g, h), near);
                if t >= near && t <= t_hit {
                    return;
                }
            }
        }
        if min(tx, ty) >= t_hit {
            break;
        }
        if tx < ty {
            i += sx;
            tx += dtx;
        } else {
            j += sy;
            ty += dty;
        }
    }
    if set_hides(eye, ray, near, t_hit) {
        return;
    }
    atomicAdd(&counts[tile.x * params.faces + best_face], 1u);
}
