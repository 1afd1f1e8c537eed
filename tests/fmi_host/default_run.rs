//! The built FMU through the `fmi` crate host (tests/common/fmi_host.rs): the default experiment,
//! its excitation against the closed form, the XML start values against the binary, and the
//! run bit for bit the library's (the FFI layer adds nothing).

use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::traits::FmiImport;

use crate::host::{ok, stale_hint, step_ok, tc, Host, AMPLITUDE, FREQUENCY, H, STEPS};
use friction_wedge::model::Parameters;
use friction_wedge::solver::{Excitation, Simulator, SolverOptions};

// ---------------------------------------------------------------------------------------
// Default experiment through the host; the excitation against its closed form
// ---------------------------------------------------------------------------------------

#[test]
fn default_run_through_host_excitation_is_the_cosine() {
    let host = Host::load();
    let mut inst = host.initialized("default");
    let (yb, ys, vs, as_) = (
        host.vr("bolster_displacement"),
        host.vr("excitation_displacement"),
        host.vr("excitation_velocity"),
        host.vr("excitation_acceleration"),
    );
    let w = 2.0 * std::f64::consts::PI * FREQUENCY;
    let check = |t: f64, v: [f64; 4]| {
        let (s, c) = (w * t).sin_cos();
        let (y, dy, ddy) = (AMPLITUDE * c, -AMPLITUDE * w * s, -AMPLITUDE * w * w * c);
        assert!(
            (v[1] - y).abs() <= 1e-12,
            "t = {t}: excitation_displacement = {:e}, A cos(2π f t) = {y:e} (diff {:e})",
            v[1],
            v[1] - y
        );
        // Same relative accuracy for the derivatives (scaled by ω, ω²).
        assert!(
            (v[2] - dy).abs() <= 1e-12 * w,
            "t = {t}: excitation_velocity {} vs {dy}",
            v[2]
        );
        assert!(
            (v[3] - ddy).abs() <= 1e-12 * w * w,
            "t = {t}: excitation_acceleration {} vs {ddy}",
            v[3]
        );
        assert!(v[0].is_finite(), "t = {t}: bolster_displacement = {}", v[0]);
    };
    let mut v = [0.0; 4];
    ok(inst.get_real(&[yb, ys, vs, as_], &mut v), "fmi2GetReal");
    check(0.0, v);
    let mut yb_min = f64::INFINITY;
    let mut yb_max = f64::NEG_INFINITY;
    for k in 0..STEPS {
        step_ok(&inst, k);
        ok(inst.get_real(&[yb, ys, vs, as_], &mut v), "fmi2GetReal");
        check(tc(k) + H, v);
        yb_min = yb_min.min(v[0]);
        yb_max = yb_max.max(v[0]);
    }
    // The bolster must actually move (not a frozen or zero output): the excitation is
    // 15 mm, so relative motion of well above 0.1 mm is expected.
    assert!(
        yb_max - yb_min > 1e-4,
        "bolster_displacement barely moves: range [{yb_min:e}, {yb_max:e}]"
    );
    let t = CoSimulation::last_successful_time(&mut inst).expect("fmi2GetRealStatus");
    assert!(
        (t - 2.0).abs() < 1e-12,
        "lastSuccessfulTime = {t} after 2000 steps of 1 ms"
    );
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    // Outputs stay readable after fmi2Terminate.
    ok(
        inst.get_real(&[ys], &mut v[..1]),
        "fmi2GetReal after Terminate",
    );
}

/// The start values the host reads from modelDescription.xml are the values the binary
/// holds before initialization (a host that trusts the XML gets the same model).
#[test]
fn xml_start_values_match_the_binary() {
    let host = Host::load();
    let mut inst = host.instantiate("starts");
    ok(
        Common::setup_experiment(&mut inst, None, 0.0, None),
        "fmi2SetupExperiment",
    );
    ok(
        Common::enter_initialization_mode(&mut inst),
        "fmi2EnterInitializationMode",
    );
    let mut n = 0;
    for v in host.import.model_description().get_model_variables() {
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            continue;
        }
        match &v.elem {
            ScalarVariableElement::Real(r) => {
                let start = r.start.unwrap_or_else(|| panic!("{} has no start", v.name));
                let mut x = [f64::NAN];
                ok(inst.get_real(&[v.value_reference], &mut x), &v.name);
                assert_eq!(x[0].to_bits(), start.to_bits(), "{}", v.name);
                n += 1;
            }
            ScalarVariableElement::Integer(i) => {
                let start = i.start.unwrap_or_else(|| panic!("{} has no start", v.name));
                let mut x = [i32::MIN];
                ok(inst.get_integer(&[v.value_reference], &mut x), &v.name);
                assert_eq!(x[0], start, "{}", v.name);
                n += 1;
            }
            _ => {}
        }
    }
    assert_eq!(n, 24, "parameters + inputs checked");
    // And the defaults the library documents are those of the XML.
    assert_eq!(host.real(&mut inst, "excitation_amplitude"), AMPLITUDE);
    assert_eq!(host.real(&mut inst, "excitation_frequency"), FREQUENCY);
    assert_eq!(
        host.real(&mut inst, "bolster_mass"),
        Parameters::default().bolster_mass
    );
}

// ---------------------------------------------------------------------------------------
// Host vs the library API: the FFI layer adds nothing
// ---------------------------------------------------------------------------------------

#[test]
fn host_run_is_bitwise_the_library_run() {
    let host = Host::load();
    let mut inst = host.initialized("ffi");
    let yb = host.vr("bolster_displacement");
    let mut sim = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        SolverOptions::default(),
        0.0,
        0.0,
    )
    .expect("the library rejects its own defaults");
    let mut v = [0.0];
    ok(inst.get_real(&[yb], &mut v), "fmi2GetReal");
    assert_eq!(
        v[0].to_bits(),
        sim.outputs().bolster_displacement.to_bits(),
        "initial bolster_displacement: FMU {:e} vs library {:e}{}",
        v[0],
        sim.outputs().bolster_displacement,
        stale_hint()
    );
    for k in 0..STEPS {
        step_ok(&inst, k);
        ok(inst.get_real(&[yb], &mut v), "fmi2GetReal");
        // The FMU's step ends at currentCommunicationPoint + communicationStepSize.
        sim.advance_to(tc(k) + H, &mut |_| {})
            .unwrap_or_else(|e| panic!("library advance_to({}) failed: {e:?}", tc(k) + H));
        let lib = sim.outputs().bolster_displacement;
        assert!(
            v[0].to_bits() == lib.to_bits(),
            "t = {}: bolster_displacement through the host {:e} != library {:e} (diff {:e}){}",
            tc(k) + H,
            v[0],
            lib,
            v[0] - lib,
            stale_hint()
        );
    }
}
