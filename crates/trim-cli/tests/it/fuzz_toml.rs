//! A bounded fuzzing run of the three TOML parsers (sweep, model and limits files): the
//! committed fixtures damaged in many ways (characters deleted, inserted, lines repeated,
//! numbers replaced by extreme ones). No input may panic a parser, and every error names the
//! file it came from.
use std::path::Path;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn damage(rng: &mut Rng, text: &str) -> String {
    let mut c: Vec<char> = text.chars().collect();
    let n = c.len();
    match rng.below(5) {
        0 => {
            let at = rng.below(n);
            let len = rng.below(40).min(n - at);
            c.drain(at..at + len);
        }
        1 => {
            const BITS: &[char] = &[
                '=', '[', ']', '{', '}', '"', '\n', '.', '#', '-', 'e', '9', ',', ' ', 'x',
                '\u{1b}', 'é', '0',
            ];
            let at = rng.below(n);
            for _ in 0..1 + rng.below(6) {
                c.insert(at, BITS[rng.below(BITS.len())]);
            }
        }
        2 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.below(lines.len());
            let mut out = lines[..=k].join("\n");
            out.push('\n');
            out += &lines[k..].join("\n");
            return out;
        }
        3 => {
            // A number replaced by an extreme one.
            let digits: Vec<usize> = (0..n).filter(|&i| c[i].is_ascii_digit()).collect();
            if let Some(&at) = digits.get(rng.below(digits.len())) {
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
                ][rng.below(7)];
                c.splice(at..end, with.chars());
            }
        }
        _ => {
            let at = rng.below(n);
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
    let parsers: [(&str, String, Parse); 3] = [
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
    ];
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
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
