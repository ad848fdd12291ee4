//! Any text as a GeoJSON scene: the reader answers with a scene or with an error naming the
//! file, never a panic; an accepted scene has finite coordinates, and each of its paths either
//! becomes a driver's path or is refused with an error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain::scene::drive::driver_path;
use roadtrain::scene::geojson;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match geojson::read(&text, "fuzz.geojson") {
        Err(e) => assert!(e.to_string().starts_with("fuzz.geojson: ")),
        Ok(scene) => {
            let finite = |l: &geo::LineString<f64>| l.coords().all(|c| c.x.is_finite() && c.y.is_finite());
            assert!(scene.kerbs.iter().all(|k| k.line.0.len() >= 2 && finite(&k.line)));
            assert!(scene.paths.iter().all(|p| finite(&p.line)));
            for p in &scene.paths {
                let _ = driver_path(p);
            }
            let _ = scene.mirrored();
        }
    }
});
