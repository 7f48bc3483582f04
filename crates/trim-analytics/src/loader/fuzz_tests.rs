//! A bounded fuzzing run of the loader: a real sweep file damaged in many ways (flipped bytes,
//! cuts, length fields set to huge values, zeroed and repeated ranges), each read in full. The
//! loader must never panic, and whenever it says a file was read completely (no loss, no
//! schema violation), the frames must be exactly those of the undamaged file: damage is
//! either reported or harmless, never laundered into data.

use std::path::Path;

use super::{load_frames, LoadOptions};

/// The seeded generator of the numerical baseline: the same damage every run.
use trim_solver::numeric::Rng;

/// A whole number below `n`.
fn below(rng: &mut Rng, n: usize) -> usize {
    ((rng.uniform() * n.max(1) as f64) as usize).min(n.max(1) - 1)
}

fn sweep_file(path: &Path) {
    let spec = trim_sweep::spec::SweepSpec::parse(
        "mode = \"subsonic\"\nmodel = \"paper-fighter\"\n[axes.alpha]\nunit = \"deg\"\nstart = 0.0\nstop = 12.0\ncount = 7\n[axes.beta]\nunit = \"deg\"\nvalues = [0.0, 4.0]\n[axes.theta]\nunit = \"deg\"\nvalues = [0.0, 10.0]\n[axes.phi]\nunit = \"deg\"\nvalues = [-20.0, 0.0, 20.0]\n",
        "fuzz.toml",
    )
    .unwrap();
    let ac = trim_solver::Aircraft::paper_fighter();
    trim_sweep::generate(&spec, &ac, path, &Default::default()).unwrap();
}

/// One kind of damage, described for the failure message.
fn damage(rng: &mut Rng, b: &mut Vec<u8>) -> String {
    let n = b.len();
    match below(rng, 6) {
        0 => {
            let k = 1 + below(rng, 4);
            let at: Vec<usize> = (0..k).map(|_| below(rng, n)).collect();
            for &i in &at {
                b[i] ^= 1 << below(rng, 8);
            }
            format!("bits flipped at {at:?}")
        }
        1 => {
            let cut = below(rng, n);
            b.truncate(cut);
            format!("cut at {cut}")
        }
        2 => {
            // A length or count field claiming the impossible.
            let at = below(rng, n.saturating_sub(8));
            let v = [u64::MAX, u32::MAX as u64, 1 << 40, 0][below(rng, 4)];
            let w = if below(rng, 2) == 0 { 8 } else { 4 };
            b[at..at + w].copy_from_slice(&v.to_le_bytes()[..w]);
            format!("{w} bytes at {at} set to {v:#x}")
        }
        3 => {
            let at = below(rng, n);
            let len = below(rng, 64).min(n - at);
            b[at..at + len].fill(0);
            format!("{len} bytes zeroed at {at}")
        }
        4 => {
            let at = below(rng, n);
            let len = below(rng, 256).min(n - at);
            let piece = b[at..at + len].to_vec();
            let to = below(rng, n);
            b.splice(to..to, piece);
            format!("{len} bytes from {at} repeated at {to}")
        }
        _ => {
            let at = below(rng, n);
            let len = below(rng, 512).min(n - at);
            b.drain(at..at + len);
            format!("{len} bytes removed at {at}")
        }
    }
}

#[test]
fn damaged_files_never_panic_and_never_pass_as_whole() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.mcap");
    sweep_file(&good);
    let bytes = std::fs::read(&good).unwrap();
    let opts = LoadOptions {
        batch_rows: 37,
        ..Default::default()
    };
    let (want, reports) = load_frames(std::slice::from_ref(&good), &opts).unwrap();
    assert!(reports[0].lost.is_none());
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    let bad = dir.path().join("bad.mcap");
    let start = std::time::Instant::now();
    let (mut runs, mut reported, mut harmless) = (0, 0, 0);
    // Bounded in count and time: a few seconds of the test suite.
    while runs < 600 && start.elapsed().as_secs() < 20 {
        let mut b = bytes.clone();
        let what = damage(&mut rng, &mut b);
        std::fs::write(&bad, &b).unwrap();
        let got = std::panic::catch_unwind(|| load_frames(std::slice::from_ref(&bad), &opts));
        let got = got.unwrap_or_else(|_| panic!("the loader panicked on: {what}"));
        runs += 1;
        match got {
            Err(_) => reported += 1,
            Ok((frames, reports)) => {
                let r = &reports[0];
                if r.lost.is_some() || r.schema_violations > 0 {
                    reported += 1;
                    continue;
                }
                harmless += 1;
                assert_eq!(
                    frames.keys().collect::<Vec<_>>(),
                    want.keys().collect::<Vec<_>>(),
                    "read as whole with other topics after: {what}"
                );
                for (topic, df) in &frames {
                    assert!(
                        df.equals_missing(&want[topic]),
                        "read as whole with other data on {topic} after: {what}"
                    );
                }
            }
        }
    }
    eprintln!(
        "fuzz: {runs} damaged files, {reported} reported, {harmless} harmless, {} bytes each",
        bytes.len()
    );
    assert!(runs >= 100, "only {runs} runs");
    // Most damage is caught; some lands where it changes nothing read (an index, the summary).
    assert!(
        reported > runs / 2,
        "{reported} of {runs} reported, {harmless} harmless"
    );
}
