//! Aerodynamic drag (`aero` of a unit): in steady straight running the tyres' longitudinal
//! forces, summed over every wheel, balance the drag ½ ρ C_d A u² exactly — rolling
//! resistance is a torque at each hub and cancels in the sum — and the drag yaws nothing.

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::vehicle::{from_toml_with, presets, Combination};

/// The default preset's text without its drag.
fn bare_text() -> String {
    let p = presets::find(presets::DEFAULT).unwrap();
    p.toml
        .lines()
        .filter(|l| !l.starts_with("aero = "))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn load(text: &str) -> Result<Combination, String> {
    from_toml_with(text, "ems.toml", &|f| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| f.to_string())
    })
    .map_err(|e| e.to_string())
}

/// The default preset without drag.
fn ems_bare() -> Combination {
    load(&bare_text()).unwrap()
}

/// The default preset with `aero` on the truck alone.
fn ems_with(aero: &str) -> Result<Combination, String> {
    let text = bare_text().replacen(
        "body = { length_m = 9.80, width_m = 2.55 }",
        &format!("body = {{ length_m = 9.80, width_m = 2.55 }}\naero = {aero}"),
        1,
    );
    load(&text)
}

#[test]
fn steady_running_balances_the_drag() {
    let (cda, rho) = (6.0, 1.2);
    let c = ems_with(&format!(
        "{{ drag_area_m2 = {cda}, x_m = 0.0, air_density_kg_m3 = {rho} }}"
    ))
    .unwrap();
    let u0 = 80.0 / 3.6;
    let inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: u0 },
        u0,
    );
    let t = simulate(&c, &inputs, &Settings::new(40.0));
    let last = t.len() - 1;
    let u = t.get("unit0_vx_m_s")[last];
    let fx: f64 = t
        .columns
        .iter()
        .filter(|col| col.name.starts_with("wheel_") && col.name.ends_with("_fx_n"))
        .map(|col| col.values[last])
        .sum();
    let ax = t.get("unit0_ax_m_s2")[last];
    let drag = 0.5 * rho * cda * u * u;
    eprintln!("u = {u:.4} m/s, Σ F_x = {fx:.2} N, drag = {drag:.2} N, a_x = {ax:.2e} m/s²");
    assert!(ax.abs() < 1e-4, "not steady: a_x = {ax}");
    assert!(
        (fx - drag).abs() < 1e-3 * drag,
        "Σ F_x = {fx}, drag = {drag}"
    );
    // Straight ahead the drag has no lateral part and turns nothing.
    assert!(t.get("unit0_yaw_rate_rad_s")[last].abs() < 1e-12);
    // Without drag the same run needs (almost) no net tyre force.
    let plain = ems_bare();
    let t = simulate(&plain, &inputs, &Settings::new(40.0));
    let last = t.len() - 1;
    let fx0: f64 = t
        .columns
        .iter()
        .filter(|col| col.name.starts_with("wheel_") && col.name.ends_with("_fx_n"))
        .map(|col| col.values[last])
        .sum();
    assert!(fx0.abs() < 1e-3 * drag, "Σ F_x without drag = {fx0}");
}

#[test]
fn bad_drag_data_is_refused_with_the_field() {
    for (aero, rule) in [
        (
            "{ drag_area_m2 = -1.0 }",
            "aero.drag_area_m2 = -1: the drag area must be positive",
        ),
        (
            "{ drag_area_m2 = 6.0, x_m = 12.0 }",
            "aero.x_m = 12: the point of action of the drag lies outside the unit's body",
        ),
        (
            "{ drag_area_m2 = 6.0, air_density_kg_m3 = 0.0 }",
            "aero.air_density_kg_m3 = 0: the air density must be positive",
        ),
        ("{ drag_area_m2 = 6.0, cd = 0.6 }", "unknown field `cd`"),
    ] {
        let e = ems_with(aero).unwrap_err();
        assert!(e.contains(rule), "{aero}: {e}");
    }
}
