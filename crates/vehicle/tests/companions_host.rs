//! The BUILT CarBody and TrackIrregularity FMUs (target/fmu/*.fmu) loaded through a real
//! FMI 2.0 importer, the `fmi` crate, as a master would: dlopen, C calls. `scripts/test` also
//! runs this binary under valgrind. Build the FMUs first: `scripts/build-fmu --host-only`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::HashMap;
use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

fn fmu(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/fmu")
        .join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run scripts/build-fmu --host-only first",
        p.display()
    );
    p
}

struct Host {
    import: Fmi2Import,
    vrs: HashMap<String, u32>,
}

impl Host {
    fn load(name: &str) -> Self {
        let import: Fmi2Import = fmi::import::from_path(fmu(name)).unwrap();
        let vrs = import
            .model_description()
            .get_model_variables()
            .map(|v| (v.name.clone(), v.value_reference))
            .collect();
        Self { import, vrs }
    }

    fn vr(&self, n: &str) -> u32 {
        *self.vrs.get(n).unwrap_or_else(|| panic!("no variable {n}"))
    }

    fn start(&self, name: &str, params: &[(&str, f64)]) -> InstanceCS {
        let mut i = self.import.instantiate_cs(name, false, false).unwrap();
        ok(Common::setup_experiment(&mut i, None, 0.0, None));
        ok(Common::enter_initialization_mode(&mut i));
        for (n, v) in params {
            ok(i.set_real(&[self.vr(n)], &[*v]));
        }
        ok(Common::exit_initialization_mode(&mut i));
        i
    }

    fn real(&self, i: &mut InstanceCS, n: &str) -> f64 {
        let mut v = [f64::NAN];
        ok(i.get_real(&[self.vr(n)], &mut v));
        v[0]
    }
}

fn ok(r: Result<Fmi2Res, Fmi2Error>) {
    assert!(matches!(r, Ok(Fmi2Res::OK)), "{r:?}");
}

const SIDES: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

#[test]
fn car_body_energy_identity_state_round_trip_and_refusals() {
    let host = Host::load("CarBody");
    let mut a = host.start(
        "a",
        &[
            ("center_plate_damping", 3.0e5),
            ("initial_bounce_displacement", 2e-3),
        ],
    );
    // Bolster ends held at fixed heights (velocity 0, consistent): the identity
    // d(kinetic + potential) = center_plate_work - damping_energy holds exactly over the run,
    // with no work (the bolsters do not move) and the damped oscillation losing energy.
    for (k, s) in SIDES.iter().enumerate() {
        let vrs = [
            host.vr(&format!("{s}_bolster_displacement")),
            host.vr(&format!("{s}_bolster_velocity")),
        ];
        ok(a.set_real(&vrs, &[1e-3 * k as f64, 0.0]));
    }
    let energy =
        |i: &mut InstanceCS| host.real(i, "kinetic_energy") + host.real(i, "potential_energy");
    let e0 = energy(&mut a);
    for k in 0..300 {
        ok(a.do_step(k as f64 * 1e-3, 1e-3, true));
    }
    let (w, d) = (
        host.real(&mut a, "center_plate_work"),
        host.real(&mut a, "damping_energy"),
    );
    let de = energy(&mut a) - e0;
    assert!(d > 0.0 && w == 0.0, "W = {w}, D = {d}");
    assert!(
        (de - (w - d)).abs() <= 1e-9 * de.abs().max(w.abs()).max(d),
        "dE = {de}, W - D = {}",
        w - d
    );
    // A non-finite input is refused and changes nothing.
    let r = host.vr("front_left_bolster_displacement");
    assert!(a.set_real(&[r], &[f64::NAN]).is_err());
    assert_eq!(host.real(&mut a, "front_left_bolster_displacement"), 0.0);
    // State: serialized, restored in another instance, both continue bit-identically.
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let mut b = host.start("b", &[]);
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    ok(b.set_fmu_state(&restored).ok());
    assert!(b.deserialize_fmu_state(&bytes[..bytes.len() - 3]).is_err());
    for i in [&mut a, &mut b] {
        ok(i.do_step(0.3, 1e-3, true));
    }
    for n in ["bounce_displacement", "pitch_velocity", "center_plate_work"] {
        assert_eq!(
            host.real(&mut a, n).to_bits(),
            host.real(&mut b, n).to_bits(),
            "{n}"
        );
    }
}

#[test]
fn track_outputs_are_the_model_at_the_instance_time() {
    use vehicle::track::{Track, TrackParameters};
    let host = Host::load("TrackIrregularity");
    let mut t = host.start("t", &[("fade_in_distance", 0.0), ("speed", 25.0)]);
    let model = Track::new(TrackParameters {
        fade_in_distance: 0.0,
        speed: 25.0,
        ..TrackParameters::default()
    })
    .unwrap();
    let h = 2.5e-3;
    for k in 0..400 {
        ok(t.do_step(k as f64 * h, h, true));
    }
    let time = 400.0 * h;
    for (k, s) in SIDES.iter().enumerate() {
        let jet = model.side_frame_jet(k, time);
        for (q, name) in ["displacement", "velocity", "acceleration"]
            .iter()
            .enumerate()
        {
            let got = host.real(&mut t, &format!("{s}_side_frame_{name}"));
            assert!(
                (got - jet[q]).abs() <= 1e-9 * jet[q].abs().max(1e-12),
                "{s} {name}: {got} vs {}",
                jet[q]
            );
        }
    }
}
