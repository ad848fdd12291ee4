//! Any text as an OpenDRIVE scene with a route through it: the reader answers with a scene or
//! with an error naming the file, never a panic; an accepted scene has finite kerbs and one
//! path, which becomes a driver's path or is refused with an error; its warnings name the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain::scene::drive::driver_path;
use roadtrain::scene::opendrive;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match opendrive::read(&text, "fuzz.xodr", "route", (90.0, 1.75), (1.75, 90.0)) {
        Err(e) => assert!(e.to_string().starts_with("fuzz.xodr: "), "{e}"),
        Ok(scene) => {
            let finite = |l: &geo::LineString<f64>| {
                l.coords().all(|c| c.x.is_finite() && c.y.is_finite())
            };
            assert!(scene.kerbs.iter().all(|k| k.line.0.len() >= 2 && finite(&k.line)));
            assert_eq!(scene.paths.len(), 1);
            assert!(scene.paths.iter().all(|p| finite(&p.line)));
            assert!(scene.warnings.iter().all(|w| w.starts_with("fuzz.xodr: ")));
            for p in &scene.paths {
                let _ = driver_path(p);
            }
        }
    }
});
