//! A bounded fuzzing run of the three TOML parsers (sweep, model and limits files): the
//! committed fixtures damaged in many ways (characters deleted, inserted, lines repeated,
//! numbers replaced by extreme ones). No input may panic a parser, and every error names the
//! file it came from.
use std::path::Path;

/// The seeded generator of the numerical baseline: the same damage every run.
use trim_solver::numeric::Rng;

/// A whole number below `n`.
fn below(rng: &mut Rng, n: usize) -> usize {
    ((rng.uniform() * n.max(1) as f64) as usize).min(n.max(1) - 1)
}

fn damage(rng: &mut Rng, text: &str) -> String {
    let mut c: Vec<char> = text.chars().collect();
    let n = c.len();
    match below(rng, 5) {
        0 => {
            let at = below(rng, n);
            let len = below(rng, 40).min(n - at);
            c.drain(at..at + len);
        }
        1 => {
            const BITS: &[char] = &[
                '=', '[', ']', '{', '}', '"', '\n', '.', '#', '-', 'e', '9', ',', ' ', 'x',
                '\u{1b}', 'é', '0',
            ];
            let at = below(rng, n);
            for _ in 0..1 + below(rng, 6) {
                c.insert(at, BITS[below(rng, BITS.len())]);
            }
        }
        2 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = below(rng, lines.len());
            let mut out = lines[..=k].join("\n");
            out.push('\n');
            out += &lines[k..].join("\n");
            return out;
        }
        3 => {
            // A number replaced by an extreme one.
            let digits: Vec<usize> = (0..n).filter(|&i| c[i].is_ascii_digit()).collect();
            if let Some(&at) = digits.get(below(rng, digits.len())) {
                let end = (at..n)
                    .find(|&i| !(c[i].is_ascii_digit() || c[i] == '.'))
                    .unwrap_or(n);
                let with = [
                    "1e309",
                    "-0.0",
                    "nan",
                    "inf",
                    "99999999999999999999",
                    "1e-320",
                    "0",
                ][below(rng, 7)];
                c.splice(at..end, with.chars());
            }
        }
        _ => {
            let at = below(rng, n);
            c.truncate(at);
        }
    }
    c.into_iter().collect()
}

fn fixture(rel: &str) -> String {
    let root = Path::new(&std::env::var_os("CARGO_MANIFEST_DIR").unwrap()).join("../..");
    std::fs::read_to_string(root.join(rel)).unwrap()
}

#[test]
fn damaged_input_files_never_panic_and_errors_name_the_file() {
    type Parse = fn(&str) -> Result<(), String>;
    let parsers: [(&str, String, Parse); 4] = [
        (
            "fixtures/sweeps/mach-section-ix.toml",
            fixture("fixtures/sweeps/mach-section-ix.toml"),
            |t| {
                trim_sweep::spec::SweepSpec::parse(t, "F.toml")
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        ),
        (
            "fixtures/limits.toml",
            fixture("fixtures/limits.toml"),
            |t| {
                trim_analytics::limits::Limits::parse(t, "F.toml")
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        ),
        (
            "fixtures/aircraft/paper-fighter-tabular.toml",
            // The first 3 000 lines: every section and several whole tables, fast to parse.
            fixture("fixtures/aircraft/paper-fighter-tabular.toml")
                .lines()
                .take(3000)
                .collect::<Vec<_>>()
                .join("\n"),
            |t| {
                trim_solver::model::parse_model(t, "F.toml")
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        ),
        (
            // Format 2: terms, control axes, the engine, an atmosphere.
            "fixtures/aircraft/stevens-lewis-f16.toml",
            fixture("fixtures/aircraft/stevens-lewis-f16.toml"),
            |t| {
                trim_solver::model::parse_model(t, "F.toml")
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
        ),
    ];
    let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
    let start = std::time::Instant::now();
    for (name, text, parse) in &parsers {
        let (mut runs, mut errors) = (0, 0);
        while runs < 400 && start.elapsed().as_secs() < 30 {
            let t = damage(&mut rng, text);
            let got = std::panic::catch_unwind(|| parse(&t));
            let got = got.unwrap_or_else(|_| panic!("{name}: the parser panicked on:\n{t}"));
            if let Err(e) = got {
                errors += 1;
                assert!(
                    e.starts_with("F.toml"),
                    "{name}: the error does not name the file: {e}"
                );
            }
            runs += 1;
        }
        assert!(
            runs >= 50 && errors > 0,
            "{name}: {runs} runs, {errors} errors"
        );
    }
}
