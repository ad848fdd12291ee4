//! A second importer: the `fmi` crate (its own modelDescription schema and binding) loads the
//! FMI 3.0 FMU of the EMS, steps it through a steady turn and compares it with the library's
//! stepping simulator; its parser reads every variable with the value reference, causality and
//! unit the FMU declares.

//!
//! The `fmi` crate builds its bindings with bindgen, which needs libclang, so this test runs only
//! with the feature `fmi-import` (`cargo test -p roadtrain-fmu --features fmi-import`; `.ci/run`
//! installs libclang and turns it on). Without the feature it says loudly that it was skipped.

#[cfg(not(feature = "fmi-import"))]
#[test]
fn the_fmi_crate_import_is_skipped_without_its_feature() {
    use std::io::Write;
    // .ci/run turns the feature on; a run that requires this test must not pass without it.
    assert!(
        std::env::var_os("ROADTRAIN_REQUIRE_FMI_IMPORT").is_none(),
        "ROADTRAIN_REQUIRE_FMI_IMPORT is set but the feature fmi-import is off"
    );
    // Straight to the terminal, past the test harness's capture.
    let _ = writeln!(
        std::io::stderr(),
        "!!! SKIPPED: the FMU import test by the `fmi` crate needs libclang and the feature \
         fmi-import (cargo test -p roadtrain-fmu --features fmi-import); .ci/run runs it"
    );
}

#[cfg(feature = "fmi-import")]
mod with_the_fmi_crate {
    use std::path::PathBuf;

    use fmi::fmi3::import::Fmi3Import;
    use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
    use fmi::traits::FmiImport;
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    use roadtrain::vehicle::presets;
    use roadtrain_fmu::description::{Interfaces, Version};
    use roadtrain_fmu::package::{bytes, Contents, Platform};

    /// The FMU binary cargo built with this test: the `fmu_binary` example (`cargo test` builds
    /// examples), or the library's own cdylib of a `cargo build`.
    fn binary() -> PathBuf {
        let exe = std::env::current_exe().unwrap();
        let profile = exe.parent().unwrap().parent().unwrap();
        let example = profile.join("examples/libfmu_binary.so");
        if example.exists() {
            example
        } else {
            profile.join("libroadtrain_fmu.so")
        }
    }

    /// The EMS packed as an FMI 3.0 FMU in `dir`, imported by the `fmi` crate.
    fn ems_fmu3(dir: &std::path::Path) -> Fmi3Import {
        let lib = binary();
        assert!(lib.exists(), "no FMU binary at {}", lib.display());
        let fmu = dir.join("ems.fmu");
        let ems = presets::find(presets::DEFAULT).unwrap();
        let binary = std::fs::read(&lib).unwrap();
        let archive = bytes(&Contents {
            version: Version::Fmi3,
            interfaces: Interfaces {
                co_simulation: true,
                model_exchange: true,
            },
            manoeuvre: None,
            vehicle_text: ems.toml,
            tyre_files: Vec::new(),
            binaries: vec![(Platform::Linux64, &binary)],
            date: "2026-12-15T00:00:00Z",
        })
        .unwrap();
        std::fs::write(&fmu, archive).unwrap();
        fmi::import::from_path(&fmu).unwrap()
    }

    /// The value reference of the variable `name`, as the `fmi` crate's parser reads it.
    fn value_reference(md: &fmi::fmi3::schema::Fmi3ModelDescription, name: &str) -> u32 {
        md.model_variables
            .iter_abstract()
            .find(|v| v.name() == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference()
    }

    #[test]
    fn the_fmi_crate_imports_and_steps_the_fmi3_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let import = ems_fmu3(dir.path());
        let md = import.model_description();
        let vr = |name: &str| value_reference(md, name);
        let (steer, phi2, y2) = (vr("steer_rad"), vr("phi2_rad"), vr("unit2_y_m"));
        let mut inst = import
            .instantiate_cs("ems", false, true, false, false, &[])
            .unwrap();
        inst.enter_initialization_mode(None, 0.0, None).unwrap();
        inst.exit_initialization_mode().unwrap();

        let mut reference = Simulator::new(
            &presets::load(presets::DEFAULT).unwrap().unwrap(),
            &SimulatorSettings::new(80.0 / 3.6),
        )
        .unwrap();
        let delta = 1f64.to_radians();
        inst.set_float64(&[steer], &[delta]).unwrap();
        reference.set_input("steer_rad", delta).unwrap();
        let (mut t, h) = (0.0, 0.01);
        let (mut ended, mut early, mut events, mut last) = (false, false, false, 0.0);
        for _ in 0..300 {
            inst.do_step(t, h, true, &mut events, &mut ended, &mut early, &mut last)
                .unwrap();
            t += h;
            reference.advance_to(t).unwrap();
            assert!(!ended && (last - t).abs() < 1e-9);
        }
        let mut out = [0.0; 2];
        inst.get_float64(&[phi2, y2], &mut out).unwrap();
        let (want_phi2, want_y2) = (
            reference.output("phi2_rad").unwrap(),
            reference.output("unit2_y_m").unwrap(),
        );
        // The same simulator under another host: the same numbers.
        assert_eq!(out[0].to_bits(), want_phi2.to_bits(), "{out:?}");
        assert_eq!(out[1].to_bits(), want_y2.to_bits());
        // After 3 s of a 1° turn at 80 km/h the semitrailer is articulated and has moved left.
        assert!(out[0].abs() > 1e-3 && out[1] > 0.1, "{out:?}");
        // A bad value is refused through the importer.
        assert!(inst.set_float64(&[steer], &[f64::NAN]).is_err());
        inst.terminate().unwrap();
    }

    /// Backing through the FMU: `reverse_speed_m_s` above 0 stops the combination, turns it
    /// round and backs it up at that speed — the library's simulator given the negative target,
    /// to the bit; a backing speed below 0 or above 25 km/h is refused.
    #[test]
    fn the_fmu_backs_up_on_its_reverse_speed_input() {
        let dir = tempfile::tempdir().unwrap();
        let import = ems_fmu3(dir.path());
        let md = import.model_description();
        let vr = |name: &str| value_reference(md, name);
        let (initial, back, vx) = (
            vr("initial_speed_m_s"),
            vr("reverse_speed_m_s"),
            vr("unit0_vx_m_s"),
        );
        let mut inst = import
            .instantiate_cs("ems", false, true, false, false, &[])
            .unwrap();
        let v = 5.0 / 3.6;
        inst.enter_initialization_mode(None, 0.0, None).unwrap();
        inst.set_float64(&[initial], &[v]).unwrap();
        inst.exit_initialization_mode().unwrap();
        let mut reference = Simulator::new(
            &presets::load(presets::DEFAULT).unwrap().unwrap(),
            &SimulatorSettings::new(v),
        )
        .unwrap();
        let (mut t, h) = (0.0, 0.05);
        let (mut ended, mut early, mut events, mut last) = (false, false, false, 0.0);
        for k in 0..800 {
            if k == 100 {
                inst.set_float64(&[back], &[v]).unwrap();
                reference.set_input("target_speed_m_s", -v).unwrap();
            }
            inst.do_step(t, h, true, &mut events, &mut ended, &mut early, &mut last)
                .unwrap();
            t += h;
            reference.advance_to(t).unwrap();
            assert!(!ended, "ended at {t}");
        }
        let mut out = [0.0; 1];
        inst.get_float64(&[vx], &mut out).unwrap();
        let want = reference.output("unit0_vx_m_s").unwrap();
        assert_eq!(out[0].to_bits(), want.to_bits(), "{} vs {want}", out[0]);
        assert!((out[0] + v).abs() < 0.01, "{}", out[0]);
        assert!(inst.set_float64(&[back], &[-1.0]).is_err());
        assert!(inst.set_float64(&[back], &[10.0]).is_err());
        inst.terminate().unwrap();
    }
}
