//! Hostile and damaged inputs, dangerous outputs: nothing lost, nothing wrong said with exit 0,
//! nothing a user wrote destroyed.
use std::path::Path;

use crate::bin;
use crate::generate::{gen, SMALL};

pub(crate) fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `path` written again through the `mcap` crate, metadata kept, each message's data passed
/// through `edit` (`None`: the message is left out).
pub(crate) fn rewrite(
    path: &Path,
    out: &Path,
    edit: impl FnMut(&str, usize, Vec<u8>) -> Option<Vec<u8>>,
) {
    rewrite_with(mcap::WriteOptions::new(), path, out, edit)
}

/// [`rewrite`] with the writer's options (chunking, compression) given.
pub(crate) fn rewrite_with(
    opts: mcap::WriteOptions,
    path: &Path,
    out: &Path,
    mut edit: impl FnMut(&str, usize, Vec<u8>) -> Option<Vec<u8>>,
) {
    let bytes = std::fs::read(path).unwrap();
    let mut w = opts
        .create(std::io::BufWriter::new(std::fs::File::create(out).unwrap()))
        .unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    for idx in &summary.metadata_indexes {
        w.write_metadata(&mcap::read::metadata(&bytes, idx).unwrap())
            .unwrap();
    }
    let mut ids = std::collections::BTreeMap::new();
    for (k, m) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
        let m = m.unwrap();
        let Some(data) = edit(&m.channel.topic, k, m.data.into_owned()) else {
            continue;
        };
        let id = *ids.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            let sid = w.add_schema(&s.name, &s.encoding, &s.data).unwrap();
            w.add_channel(sid, &m.channel.topic, "json", &m.channel.metadata)
                .unwrap()
        });
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.publish_time,
            },
            &data,
        )
        .unwrap();
    }
    w.finish().unwrap();
}

pub(crate) fn analyze_json(
    file: &Path,
    extra: &[&str],
) -> (std::process::Output, serde_json::Value) {
    let o = bin()
        .arg("analyze")
        .arg(file)
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    let v = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o, v)
}

pub(crate) fn trims(v: &serde_json::Value) -> u64 {
    v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["real_trims"].as_u64().unwrap())
        .sum()
}

#[test]
fn outputs_never_replace_an_input_a_folder_or_a_device() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(&sweep, SMALL).unwrap();
    let run = |out: &Path| {
        bin()
            .arg("generate")
            .arg("--sweep")
            .arg(&sweep)
            .arg("-q")
            .arg("-o")
            .arg(out)
            .output()
            .unwrap()
    };
    for out in [sweep.as_path(), dir.path(), Path::new("/dev/null")] {
        let o = run(out);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}: {}",
            out.display(),
            stderr(&o)
        );
    }
    assert_eq!(std::fs::read_to_string(&sweep).unwrap(), SMALL);
    {
        use std::os::unix::fs::FileTypeExt;
        let m = std::fs::metadata("/dev/null").unwrap();
        assert!(m.file_type().is_char_device(), "/dev/null was replaced");
    }
    // A symlink to a previous output is followed: the file is replaced, the link stays.
    let real = dir.path().join("real.mcap");
    std::fs::write(&real, b"old").unwrap();
    let link = dir.path().join("link.mcap");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    assert!(run(&link).status.success());
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read(&real).unwrap().starts_with(mcap::MAGIC));
    // --annotate onto its own input.
    let o = bin()
        .arg("analyze")
        .arg(&real)
        .arg("--annotate")
        .arg(&link)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("an input of this run"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_message_that_violates_its_schema_is_lost_not_analysed() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let good = dir.path().join("s.mcap");
    let bad = dir.path().join("bad.mcap");
    let mut done = false;
    rewrite(&good, &bad, |topic, _, data| {
        if done || !topic.contains("/branch_") {
            return Some(data);
        }
        done = true;
        let mut v: serde_json::Value = serde_json::from_slice(&data).unwrap();
        v["speed_ratio"] = "fast".into();
        Some(serde_json::to_vec(&v).unwrap())
    });
    let (o, all) = analyze_json(&good, &[]);
    assert!(o.status.success());
    let (o, v) = analyze_json(&bad, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_eq!(v["files"][0]["schema_violations"], 1);
    assert!(stderr(&o).contains("speed_ratio"), "{}", stderr(&o));
    assert_eq!(trims(&v), trims(&all) - 1);
}

#[test]
fn a_file_cut_at_a_record_boundary_or_holding_only_the_magic_is_a_loss() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let bytes = std::fs::read(dir.path().join("s.mcap")).unwrap();
    // The records of the data section, to cut exactly before the data end record.
    let mut pos = 8;
    let mut data_end = None;
    while pos + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if bytes[pos] == mcap::records::op::DATA_END {
            data_end = Some(pos);
            break;
        }
        pos += 9 + len;
    }
    let data_end = data_end.expect("a data end record");
    for (name, cut) in [("cut.mcap", data_end), ("magic.mcap", 8)] {
        let p = dir.path().join(name);
        std::fs::write(&p, &bytes[..cut]).unwrap();
        let (o, _) = analyze_json(&p, &[]);
        assert_eq!(o.status.code(), Some(3), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("cut short"), "{name}: {}", stderr(&o));
        let info = bin().arg("info").arg(&p).output().unwrap();
        assert_eq!(
            info.status.code(),
            Some(1),
            "info {name}: {}",
            stderr(&info)
        );
    }
    // A shard whose metadata promises more points than it holds: drop the last /trim/points
    // message (a writer that stopped between two records and closed the file).
    let short = dir.path().join("short.mcap");
    let n = crate::generate::messages(&dir.path().join("s.mcap")).len();
    let total_points = crate::generate::messages(&dir.path().join("s.mcap"))
        .iter()
        .filter(|(t, _, _)| t == "/trim/points")
        .count();
    let mut seen_points = 0;
    let mut keep = vec![true; n];
    for (k, (t, _, _)) in crate::generate::messages(&dir.path().join("s.mcap"))
        .iter()
        .enumerate()
    {
        if t == "/trim/points" {
            seen_points += 1;
            if seen_points == total_points {
                keep[k] = false;
            }
        }
    }
    rewrite(&dir.path().join("s.mcap"), &short, |_, k, data| {
        keep[k].then_some(data)
    });
    let (o, v) = analyze_json(&short, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let lost = v["files"][0]["lost"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(lost.contains("grid points"), "{lost}");
}

#[test]
fn damaged_inputs_are_not_annotated_and_annotating_twice_replaces_the_analysis() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let good = dir.path().join("s.mcap");
    let a1 = dir.path().join("a1.mcap");
    let a2 = dir.path().join("a2.mcap");
    assert!(bin()
        .arg("analyze")
        .arg(&good)
        .arg("--annotate")
        .arg(&a1)
        .output()
        .unwrap()
        .status
        .success());
    let o = bin()
        .arg("analyze")
        .arg(&a1)
        .arg("--annotate")
        .arg(&a2)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let topics = |p: &Path| {
        let mut t: Vec<(String, usize)> = Vec::new();
        for (topic, _, _) in crate::generate::messages(p) {
            match t.iter_mut().find(|(x, _)| *x == topic) {
                Some((_, n)) => *n += 1,
                None => t.push((topic, 1)),
            }
        }
        t.sort();
        t
    };
    assert_eq!(topics(&a1), topics(&a2));
    let meta = |p: &Path| {
        let b = std::fs::read(p).unwrap();
        let s = mcap::Summary::read(&b).unwrap().unwrap();
        s.metadata_indexes
            .iter()
            .filter(|m| m.name == "trim-mcap.analysis")
            .count()
    };
    assert_eq!(meta(&a2), 1);
    // A flipped byte in a chunk: no annotated copy, exit 3.
    let mut bytes = std::fs::read(&good).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x55;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let out = dir.path().join("bad-annotated.mcap");
    let o = bin()
        .arg("analyze")
        .arg(&bad)
        .arg("--annotate")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(!out.exists());
    assert!(stderr(&o).contains("not written"), "{}", stderr(&o));
    let info = bin().arg("info").arg(&bad).output().unwrap();
    assert_eq!(info.status.code(), Some(1), "{}", stderr(&info));
    assert!(stderr(&info).contains("damaged"), "{}", stderr(&info));
}

/// A sweep big enough to still run when the signal comes.
const LONG: &str = r#"
mode = "subsonic"
model = "paper-fighter"
[axes.alpha]
unit = "deg"
start = 0
stop = 20
count = 200
[axes.beta]
unit = "deg"
values = [0.0, 2.0]
[axes.theta]
unit = "deg"
start = -10
stop = 30
count = 100
[axes.phi]
unit = "deg"
start = -30
stop = 30
count = 100
"#;

#[test]
fn interrupted_runs_leave_no_temporary_file_and_stale_ones_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("long.toml");
    std::fs::write(&sweep, LONG).unwrap();
    let out = dir.path().join("long.mcap");
    for sig in ["INT", "TERM", "HUP", "BUS"] {
        let child = bin()
            .arg("generate")
            .arg("--sweep")
            .arg(&sweep)
            .arg("--viz")
            .arg("-q")
            .arg("-o")
            .arg(&out)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the temporary file exists: the sweep is running.
        let t0 = std::time::Instant::now();
        let tmp = dir.path().join(format!(".long.mcap.tmp-{}", child.id()));
        while !tmp.exists() && t0.elapsed().as_secs() < 20 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(tmp.exists(), "the sweep did not start");
        let kill = std::process::Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        if sig == "BUS" {
            // What a truncated mapped input raises: a message and exit 1, not a silent death
            // (its temporary is left for the next run, tested below).
            assert_eq!(o.status.code(), Some(1), "{sig}: {:?}", o.status);
            assert!(stderr(&o).contains("SIGBUS"), "{}", stderr(&o));
            assert!(!out.exists());
            continue;
        }
        assert!(!o.status.success(), "{sig}: {:?}", o.status);
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "long.toml")
            .collect();
        assert!(left.is_empty(), "{sig}: {left:?}");
    }
    // The SIGBUS run's temporary is removed by the next run into the folder.
    let o = gen(dir.path(), SMALL, "long.mcap", &["-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("interrupted earlier run"),
        "{}",
        stderr(&o)
    );
    // What a SIGKILL leaves: a temporary of a process that is gone, removed by the next run.
    let stale = dir.path().join(".s.mcap.tmp-4194311");
    std::fs::write(&stale, b"half a file").unwrap();
    let o = gen(dir.path(), SMALL, "s.mcap", &["-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists());
    assert!(
        stderr(&o).contains("interrupted earlier run"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn absurd_requests_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    // 8.4·10¹⁰ points (about 20 TB, three days): refused with the estimate, nothing written.
    let huge = SMALL.replace("count = 9", "count = 1000000000");
    let o = gen(dir.path(), &huge, "huge.mcap", &["-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert!(!dir.path().join("huge.mcap").exists());
    for args in [
        &[
            "--turn-rate-ratio",
            "1e300",
            "--speed-ratio",
            "3",
            "--alpha",
            "0.1",
            "--beta",
            "0",
        ][..],
        &[
            "--turn-rate-ratio",
            "0.1",
            "--airspeed-mps",
            "1e12",
            "--alpha",
            "0.1",
            "--beta",
            "0",
        ],
        &[
            "--turn-rate-ratio",
            "0.1",
            "--speed-ratio",
            "3",
            "--alpha",
            "1e9",
            "--beta",
            "0",
        ],
    ] {
        let o = bin()
            .args(["solve", "mach", "--model", "paper-transonic"])
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("physical range"), "{}", stderr(&o));
    }
}

/// Length fields inside records that claim far more than the record holds (the compression
/// name and the records of a chunk, the strings of summary records): an error or a loss naming
/// the damage, never an abort on a huge allocation.
/// An error names the user's path and says the OS error once.
#[test]
fn errors_name_the_path_and_say_the_os_error_once() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.mcap");
    let sweep = dir.path().join("missing.toml");
    for args in [
        vec!["analyze".into(), missing.display().to_string()],
        vec!["info".into(), missing.display().to_string()],
        vec![
            "generate".into(),
            "--sweep".into(),
            sweep.display().to_string(),
        ],
        vec![
            "solve".into(),
            "subsonic".into(),
            "--theta".into(),
            "0".into(),
            "--phi".into(),
            "0".into(),
            "--alpha".into(),
            "0".into(),
            "--beta".into(),
            "0".into(),
            "--model".into(),
            dir.path().display().to_string(),
        ],
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(dir.path().to_str().unwrap()), "{args:?}: {e}");
        assert!(e.matches("os error").count() <= 1, "{args:?}: {e}");
    }
}
