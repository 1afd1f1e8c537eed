//! The built FMU through the `fmi` crate host (tests/common/fmi_host.rs): independent instances
//! (interleaved in one loaded library, in two separately loaded copies, on two threads) each
//! give the run they give alone.

use fmi::fmi2::instance::{Common, InstanceCS};

use crate::host::{assert_same_runs, ok, step_ok, Host, Outs};

/// Instance B gets other parameters, so any leak between the two instances shows.
fn instantiate_b(host: &Host, name: &str) -> InstanceCS {
    let mut b = host.instantiate(name);
    ok(
        b.set_real(
            &[
                host.vr("excitation_frequency"),
                host.vr("excitation_amplitude"),
                host.vr("bolster_mass"),
            ],
            &[5.0, 0.01, 0.9],
        ),
        "setReal on b",
    );
    Host::initialize(&mut b);
    b
}

/// The default instance a and the differently parameterized b, each run alone for n steps.
fn alone_runs(host: &Host, n: usize) -> (Vec<Outs>, Vec<Outs>) {
    let alone_a = host.run(&mut host.initialized("alone a"), 0, n);
    let alone_b = host.run(&mut instantiate_b(host, "alone b"), 0, n);
    (alone_a, alone_b)
}

#[test]
fn interleaved_instances_equal_each_alone() {
    let host = Host::load();
    let n = 1000;
    let (alone_a, alone_b) = alone_runs(&host, n);
    assert_ne!(alone_a[n - 1], alone_b[n - 1], "a and b must differ");

    // Same loaded library (shared statics): instantiate both, then step alternately.
    let mut a = host.instantiate("a");
    let mut b = instantiate_b(&host, "b");
    Host::initialize(&mut a);
    let (mut ra, mut rb) = (vec![], vec![]);
    for k in 0..n {
        step_ok(&a, k);
        step_ok(&b, k);
        rb.push(host.outs(&mut b));
        ra.push(host.outs(&mut a));
    }
    assert_same_runs(&alone_a, &ra, "a interleaved with b");
    assert_same_runs(&alone_b, &rb, "b interleaved with a");

    // And one instance from each of two separately loaded copies.
    let other = Host::load();
    let mut a = host.initialized("a2");
    let mut b = instantiate_b(&other, "b2");
    let (mut ra, mut rb) = (vec![], vec![]);
    for k in 0..n {
        step_ok(&b, k);
        step_ok(&a, k);
        ra.push(host.outs(&mut a));
        rb.push(other.outs(&mut b));
    }
    assert_same_runs(&alone_a, &ra, "a (load 1) interleaved with b (load 2)");
    assert_same_runs(&alone_b, &rb, "b (load 2) interleaved with a (load 1)");
}

/// Two instances on two threads at once (canBeInstantiatedOnlyOncePerProcess="false"; each
/// instance used by one thread at a time, as FMI 2.0 allows).
#[test]
fn instances_on_two_threads_equal_each_alone() {
    let host = Host::load();
    let n = 1000;
    let (alone_a, alone_b) = alone_runs(&host, n);
    let (ra, rb) = std::thread::scope(|s| {
        let ta = s.spawn(|| {
            let mut a = host.initialized("thread a");
            host.run(&mut a, 0, n)
        });
        let tb = s.spawn(|| {
            let mut b = instantiate_b(&host, "thread b");
            host.run(&mut b, 0, n)
        });
        (ta.join().unwrap(), tb.join().unwrap())
    });
    assert_same_runs(&alone_a, &ra, "a on its own thread");
    assert_same_runs(&alone_b, &rb, "b on its own thread");
}
