//! The C peer of `cargo bench --bench c_peer` does prp3's arithmetic: its loops, built
//! here with the system's C compiler (no fused multiply-adds at -O2 on x86-64's
//! baseline), end where prp3's runs of the same configurations end. Without this the
//! bench's ratios could compare prp3 with a loop that does other work.

#[path = "../../benches/c/peer.rs"]
mod peer;

use prp3::interrupt::Never;
use prp3::servo::{Method, Record, Servo};

const STEPS: u64 = 20_000;

/// The final angle of prp3's single run of lane `lane`'s configuration.
fn prp3_angle(method: Method, lane: usize) -> f64 {
    let c = peer::config(method, lane, STEPS);
    let r = peer::quintic(c.duration_s);
    let resp = Servo::new(&c)
        .unwrap()
        .run(
            &r,
            c.surface.schedule().unwrap(),
            Record::Every(STEPS as usize),
            &Never,
        )
        .unwrap();
    *resp.output.last().unwrap()
}

#[test]
fn the_c_loops_end_where_prp3_ends() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("c_peer_test");
    std::fs::create_dir_all(&dir).unwrap();
    let constants = dir.join("constants.bin");
    peer::write_constants(&constants, STEPS);
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let exe = peer::compile(&dir, &cc, &[&["-O2"]]).expect("the C peer builds");
    let rows = peer::run_c(&exe[0], &constants, STEPS, 1);
    let row = |name: &str| rows.iter().find(|r| r.name == name).expect(name);
    let last = peer::LANES - 1;
    let (trap, samp) = (
        prp3_angle(Method::Trapezoidal, 0),
        prp3_angle(Method::Sampled, 0),
    );
    let (trap_l, samp_l) = (
        prp3_angle(Method::Trapezoidal, last),
        prp3_angle(Method::Sampled, last),
    );
    // The runs moved, and the last lane (K_P0 = 47) is another system than lane 0's.
    assert!(
        trap > 0.0 && samp > 0.0,
        "the runs moved: {trap}, {samp} deg"
    );
    assert_ne!(trap, trap_l);
    assert_ne!(samp, samp_l);
    // They agree to 3·10⁻¹⁵ here (the C compiler may associate a few sums otherwise).
    let close = |c: f64, p: f64| (c - p).abs() <= 1e-13 * p.abs();
    for (name, first, last) in [
        ("trapezoidal", trap, trap),
        ("trapezoidal_lanes8", trap, trap_l),
        ("sampled", samp, samp),
        ("sampled_lanes8", samp, samp_l),
    ] {
        let r = row(name);
        assert!(
            close(r.theta, first),
            "{name}: C {} against prp3 {first}",
            r.theta
        );
        assert!(
            close(r.theta_last, last),
            "{name}, last lane: C {} against prp3 {last}",
            r.theta_last
        );
    }
}
