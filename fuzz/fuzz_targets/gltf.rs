//! glTF 2.0 scenes: the input is `scene.glb` (when it starts with the GLB
//! magic) or `scene.gltf`, loaded alone as a scenario (`Scenario::load`:
//! the gltf crate's parse, our accessor reads, animation sampling, roles,
//! the generated grid and the world build). The folder also holds
//! `buffer.bin`, so that external buffer URIs have a file to find.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fn dir() -> &'static std::path::Path {
    static DIR: OnceLock<std::path::PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = vp4d_fuzz::subdir("gltf");
        // 4 KiB of small f32 values and u16 indices alike.
        let bin: Vec<u8> = (0..1024u32).flat_map(|i| ((i % 7) as f32 * 0.5).to_le_bytes()).collect();
        vp4d_fuzz::write(&d, "buffer.bin", &bin);
        d
    })
}

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let name = if data.starts_with(b"glTF") { "scene.glb" } else { "scene.gltf" };
    let path = vp4d_fuzz::write(dir(), name, data);
    let _ = vp4d::Scenario::load(&path);
});
