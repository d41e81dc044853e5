// The skeleton scene: a checkered ground plane at y = 0 with soft shadows
// under each bone (drawn at one sample per pixel: the checker is filtered
// analytically and the shadows are soft, so neither aliases), then lit
// instanced meshes (bones as cylinders, joints as spheres) drawn with 4× MSAA
// into a tile around the skeletons and composited over the ground.

struct Scene {
    view_proj: mat4x4<f32>,
    // Camera position (world), w unused.
    eye: vec4<f32>,
    // Unit direction towards the key light (world), w unused.
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> scene: Scene;

// Half the side of the square ground quad, world units (≈ metres).
const GROUND_HALF_SIZE: f32 = 40.0;
// Side of a checker square.
const CHECKER_CELL: f32 = 0.5;
// Ground shades of the two checker squares, and where it fades to white.
const GROUND_LIGHT: f32 = 0.965;
const GROUND_DARK: f32 = 0.915;
const FADE_START: f32 = 16.0;
const FADE_END: f32 = 40.0;

// A box-filtered checker: 0 or 1 inside squares, blended across edges by the
// pixel footprint so distant squares do not shimmer.
fn ground_shade(world: vec3<f32>) -> f32 {
    let p = world.xz / CHECKER_CELL;
    let w = max(fwidth(p), vec2<f32>(1e-4));
    let i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
    let checker = 0.5 - 0.5 * i.x * i.y;
    let base = mix(GROUND_LIGHT, GROUND_DARK, checker);
    let fade = smoothstep(FADE_START, FADE_END, length(world - scene.eye.xyz));
    return mix(base, 1.0, fade);
}

// ---- meshes -----------------------------------------------------------------

struct MeshIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // Model matrix columns.
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    // rgb colour; w is a depth bias in NDC units (towards the camera).
    @location(6) colour: vec4<f32>,
};

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
};

@vertex
fn vs_mesh(v: MeshIn) -> MeshOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = model * vec4<f32>(v.position, 1.0);
    var clip = scene.view_proj * world;
    clip.z = clip.z - v.colour.w * clip.w;
    var out: MeshOut;
    out.clip = clip;
    out.world = world.xyz;
    // The meshes are scaled along their own axes only, so M·n keeps the
    // direction of the true normal for the cylinder's sides and the spheres.
    out.normal = (model * vec4<f32>(v.normal, 0.0)).xyz;
    out.colour = v.colour.rgb;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = scene.light.xyz;
    let v = normalize(scene.eye.xyz - in.world);
    let h = normalize(l + v);
    let key = max(dot(n, l), 0.0);
    let fill = max(dot(n, normalize(vec3<f32>(-l.x, 0.4, -l.z))), 0.0);
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
    let specular = pow(max(dot(n, h), 0.0), 40.0);
    let lit = in.colour * (0.38 + 0.55 * key + 0.18 * fill) + vec3<f32>(0.28 * specular + 0.10 * rim);
    return vec4<f32>(min(lit, vec3<f32>(1.0)), 1.0);
}

// ---- ground -----------------------------------------------------------------

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_ground(@builtin(vertex_index) index: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[index] * GROUND_HALF_SIZE;
    let world = vec3<f32>(corner.x, 0.0, corner.y);
    var out: GroundOut;
    out.clip = scene.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    return vec4<f32>(vec3<f32>(ground_shade(in.world)), 1.0);
}

// ---- shadows ----------------------------------------------------------------
// One quad per bone around the bone's shadow (the segment projected along the
// light onto the ground). Drawn with min blending over the ground, so where
// shadows overlap the darker wins instead of the two adding up.

struct ShadowIn {
    // start.xz, end.xz of the projected segment.
    @location(0) segment: vec4<f32>,
    // x: radius of the soft edge, y: strength at the centre (0..1).
    @location(1) shape: vec4<f32>,
};

struct ShadowOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) segment: vec4<f32>,
    @location(2) @interpolate(flat) shape: vec4<f32>,
};

@vertex
fn vs_shadow(@builtin(vertex_index) index: u32, s: ShadowIn) -> ShadowOut {
    let a = s.segment.xy;
    let b = s.segment.zw;
    let radius = s.shape.x;
    var along = b - a;
    let len = length(along);
    if (len > 1e-6) {
        along = along / len;
    } else {
        along = vec2<f32>(1.0, 0.0);
    }
    let across = vec2<f32>(-along.y, along.x);
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[index];
    // x: -1 at a (pushed back by the radius), +1 at b (pushed on); y: across.
    let base = select(a - along * radius, b + along * radius, c.x > 0.0);
    let p = base + across * (c.y * radius);
    let world = vec3<f32>(p.x, 0.0, p.y);
    var out: ShadowOut;
    out.clip = scene.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.segment = s.segment;
    out.shape = s.shape;
    return out;
}

@fragment
fn fs_shadow(in: ShadowOut) -> @location(0) vec4<f32> {
    let a = in.segment.xy;
    let b = in.segment.zw;
    let p = in.world.xz;
    let ab = b - a;
    let t = clamp(dot(p - a, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
    let d = length(p - (a + ab * t));
    let radius = in.shape.x;
    let occlusion = in.shape.y * (1.0 - smoothstep(0.15 * radius, radius, d));
    let shade = ground_shade(in.world) * (1.0 - occlusion);
    return vec4<f32>(vec3<f32>(shade), 1.0);
}

// ---- composite ---------------------------------------------------------------
// The resolved skeleton tile (premultiplied by coverage) over the frame.

struct Tile {
    // Top-left pixel of the tile in the frame, and its size in pixels.
    origin: vec2<f32>,
    size: vec2<f32>,
    // The frame's size in pixels.
    frame: vec2<f32>,
    unused: vec2<f32>,
};

@group(0) @binding(0) var tile_pixels: texture_2d<f32>;
@group(0) @binding(1) var<uniform> tile: Tile;

@vertex
fn vs_composite(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let pixel = tile.origin + corners[index] * tile.size;
    let ndc = vec2<f32>(pixel.x / tile.frame.x * 2.0 - 1.0, 1.0 - pixel.y / tile.frame.y * 2.0);
    return vec4<f32>(ndc, 0.0, 1.0);
}

@fragment
fn fs_composite(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(floor(position.xy - tile.origin));
    return textureLoad(tile_pixels, texel, 0);
}
