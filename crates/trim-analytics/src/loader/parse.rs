//! The third layer: a batch of queued messages parsed into one frame per channel, every
//! channel's slices on the pool at once. Each message goes through the fast reader
//! ([`super::fastjson`]) or, where it gives up, the serde path ([`super::serde_row`]), the
//! reference; both fill the same columns ([`super::columns`]).

use std::sync::Arc;

use polars::prelude::*;
use rayon::prelude::*;

use super::columns::{ColData, ColKind, ColSpec, Node};
use super::error::LoadError;
use super::route::{MsgRef, Pending};
use super::validate::{validate_row, Why};

/// Parses a batch of pending messages into one frame per channel, handed to `out`.
pub(super) fn parse_pending(
    path: &str,
    p: &Pending,
    file: &[u8],
    violations: &std::sync::Mutex<Violations>,
    out: &mut impl FnMut(Arc<str>, DataFrame) -> bool,
) -> Result<bool, LoadError> {
    let bytes = |m: &MsgRef| -> &[u8] {
        let b: &[u8] = if m.buf == usize::MAX {
            file
        } else {
            &p.bufs[m.buf]
        };
        &b[m.start..m.end]
    };
    // Every channel's rows in slices, all slices of the batch on the pool at once: a batch
    // splits over a few channels of a few thousand rows each, and one channel at a time
    // would leave cores idle.
    let channels: Vec<_> = p.by_channel.values().collect();
    let slices: Vec<(usize, &[MsgRef])> = channels
        .iter()
        .enumerate()
        .flat_map(|(ci, (_, msgs))| msgs.chunks(PARSE_SLICE_ROWS).map(move |s| (ci, s)))
        .collect();
    let parts: Vec<Result<DataFrame, LoadError>> = slices
        .par_iter()
        .map(|&(ci, msgs)| {
            let ch = &channels[ci].0;
            let (specs, tree) = ch.cols.as_ref().expect("only JSON channels are queued");
            build(path, &ch.topic, specs, tree, msgs, &bytes, violations)
        })
        .collect();
    let mut parts = slices.iter().zip(parts).peekable();
    while let Some(&(&(ci, _), _)) = parts.peek() {
        let mut frame: Option<DataFrame> = None;
        while let Some((_, part)) = parts.next_if(|(&(c, _), _)| c == ci) {
            let part = part?;
            match &mut frame {
                Some(f) => {
                    f.vstack_mut_owned(part)?;
                }
                None => frame = Some(part),
            }
        }
        let frame = frame.expect("a channel is queued with at least one message");
        if !out(channels[ci].0.topic.clone(), frame) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Rows per parsing task (one polars chunk each).
const PARSE_SLICE_ROWS: usize = 4096;

/// One message into the current row of `cols` (slots already pushed as null): the fast
/// reader, or the serde path where it gives up (the reference, and the one that reports
/// malformed JSON and values of the wrong type: `Ok(Some(col))`, the first such column).
pub(super) fn read_message(
    data: &[u8],
    tree: &Node,
    cols: &mut [ColData],
) -> Result<Option<usize>, serde_json::Error> {
    if super::fastjson::read_row(data, tree, cols).is_ok() {
        return Ok(None);
    }
    for c in cols.iter_mut() {
        c.clear_last();
    }
    super::serde_row::serde_row(data, tree, cols)
}

/// [`read_message`], then the schema's other rules ([`validate_row`]): the first broken rule.
pub(super) fn read_valid_message(
    data: &[u8],
    specs: &[ColSpec],
    tree: &Node,
    cols: &mut [ColData],
) -> Result<Option<(usize, Why)>, serde_json::Error> {
    Ok(match read_message(data, tree, cols)? {
        Some(col) => Some((col, Why::Type)),
        None => validate_row(specs, cols),
    })
}

/// Messages that violated their channel's schema (a value of the wrong JSON type): dropped
/// from the frames, counted, the first one described.
#[derive(Debug, Default)]
pub(super) struct Violations {
    /// How many.
    pub(super) count: u64,
    /// The first, as `topic …, log_time …: field `…` …`.
    pub(super) first: Option<String>,
}

impl Violations {
    fn add(&mut self, topic: &str, log_time: u64, spec: &ColSpec, why: Why) {
        self.count += 1;
        let field = &spec.name;
        let want = match spec.kind {
            ColKind::F64 => "a number",
            ColKind::I64 => "an integer",
            ColKind::Bool => "a boolean",
            ColKind::Str => "a string",
            ColKind::Json if spec.rules.array => "an array",
            ColKind::Json => "JSON",
        };
        let what = match why {
            Why::Type => format!("is not {want} (of the schema's length)"),
            Why::Missing => format!("is missing or null where the schema requires {want}"),
            Why::BelowMinimum => format!(
                "is below the schema's minimum {}",
                spec.rules.minimum.unwrap_or(f64::NAN)
            ),
            Why::NotAllowed => "is none of the values the schema allows".to_string(),
        };
        self.first.get_or_insert_with(|| {
            format!("topic {topic}, log_time {log_time}: field `{field}` {what}")
        });
    }
}

/// Parses a slice of one channel's messages into a frame.
fn build<'b>(
    path: &str,
    topic: &str,
    specs: &[ColSpec],
    tree: &Node,
    chunk: &[MsgRef],
    bytes: &(dyn Fn(&MsgRef) -> &'b [u8] + Sync),
    violations: &std::sync::Mutex<Violations>,
) -> Result<DataFrame, LoadError> {
    let mut cols: Vec<ColData> = specs.iter().map(|s| ColData::of(s, chunk.len())).collect();
    let mut times = Vec::with_capacity(chunk.len());
    let mut seqs = Vec::with_capacity(chunk.len());
    for m in chunk {
        for c in cols.iter_mut() {
            c.push_null();
        }
        let mismatch = read_valid_message(bytes(m), specs, tree, &mut cols).map_err(|e| {
            LoadError::BadMessage {
                path: path.to_string(),
                topic: topic.to_string(),
                log_time: m.log_time,
                source: e,
            }
        })?;
        if let Some((col, why)) = mismatch {
            // Never analysed as valid: the row goes, the report says why.
            for c in cols.iter_mut() {
                c.pop_last();
            }
            violations.lock().unwrap_or_else(|e| e.into_inner()).add(
                topic,
                m.log_time,
                &specs[col],
                why,
            );
            continue;
        }
        times.push(m.log_time as i64);
        seqs.push(m.sequence as i64);
    }
    let n = times.len();
    let mut columns: Vec<Column> = Vec::with_capacity(specs.len() + 3);
    columns.push(Column::new_scalar(
        "topic".into(),
        Scalar::new(DataType::String, AnyValue::StringOwned(topic.into())),
        n,
    ));
    columns.push(Series::new("log_time".into(), times).into());
    columns.push(Series::new("sequence".into(), seqs).into());
    for (c, s) in cols.into_iter().zip(specs.iter()) {
        if s.keep {
            columns.push(c.into_column(&s.name));
        }
    }
    Ok(DataFrame::new(n, columns)?)
}

#[cfg(test)]
mod tests {
    use super::super::columns::{columns_from_schema, tree};
    use super::super::serde_row::serde_row;
    use super::*;

    /// The fast reader and the serde path give the same columns on valid input, and the fast
    /// reader never accepts what serde rejects.
    #[test]
    fn fast_reader_matches_serde() {
        let schema = serde_json::json!({
            "type": "object",
            "properties": {
                "a": {"type": "number"},
                "n": {"type": "integer"},
                "b": {"type": "boolean"},
                "s": {"type": "string"},
                "e": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                "o": {"type": "object", "properties": {"x": {"type": "number"}}},
                "j": {"type": "array", "items": {"type": "integer"}}
            }
        });
        let specs = columns_from_schema(&schema);
        let tree = tree(&specs);
        type Reader<'r> = &'r dyn Fn(&[u8], &mut [ColData]) -> Result<(), String>;
        let run = |text: &str, f: Reader<'_>| {
            let mut cols: Vec<ColData> = specs.iter().map(|s| ColData::new(s.kind, 1)).collect();
            for c in cols.iter_mut() {
                c.push_null();
            }
            f(text.as_bytes(), &mut cols).map(|()| cols)
        };
        let fast = |b: &[u8], c: &mut [ColData]| {
            super::super::fastjson::read_row(b, &tree, c).map_err(|_| "gave up".to_string())
        };
        let both = |b: &[u8], c: &mut [ColData]| {
            read_message(b, &tree, c)
                .map_err(|e| e.to_string())
                .and_then(|m| match m {
                    None => Ok(()),
                    Some(col) => Err(format!("mismatch in column {col}")),
                })
        };
        let serde = |b: &[u8], c: &mut [ColData]| {
            serde_row(b, &tree, c)
                .map_err(|e| e.to_string())
                .and_then(|m| match m {
                    None => Ok(()),
                    Some(col) => Err(format!("mismatch in column {col}")),
                })
        };
        // (input, the fast reader handles it itself)
        let valid = [
            (
                r#"{"a":1.5,"n":3,"b":true,"s":"hi","e":[1,2,3],"o":{"x":-0.0}}"#,
                true,
            ),
            ("{ \"a\" : 1.5 ,\n\t\"e\" : [ 1 , 2.5e-3 , -0 ] }\r\n", true),
            (
                r#"{"zz":{"q":[1,{"r":null}],"w":"v"},"e":[1e-300,2.5E+10,-0],"a":-12345678901234567890123}"#,
                true,
            ),
            (r#"{"a":null,"e":null,"o":{}}"#, true),
            (r#"{"a":18446744073709551616}"#, true),
            (r#"{"a":1,"a":2}"#, true),
            ("{}", true),
            (r#"{"a":0.1,"b":false,"n":-7,"o":{"x":1,"y":[]}}"#, true),
            (r#"{"s":"a\"b\\\u00e9","a":2}"#, false),
            (r#"{"s":"é","ключ":1,"a":3}"#, false),
            (r#"{"j":[1, 2,3],"a":4}"#, true),
            (
                r#"{"j":[],"n":123456789012345678,"a":-1234567890123456789}"#,
                true,
            ),
        ];
        for (text, handled) in valid {
            let want = run(text, &serde).unwrap_or_else(|e| panic!("{text}: serde: {e}"));
            // Debug text compares −0.0 and 0.0 apart.
            let want = format!("{want:?}");
            assert_eq!(format!("{:?}", run(text, &both).unwrap()), want, "{text}");
            match run(text, &fast) {
                Ok(got) => {
                    assert!(handled, "{text}: expected the fast reader to give up");
                    assert_eq!(format!("{got:?}"), want, "{text}");
                }
                Err(_) => assert!(!handled, "{text}: the fast reader gave up"),
            }
        }
        for text in [
            r#"{"a":1,}"#,
            r#"{"a":01}"#,
            r#"{"a":1e400}"#,
            r#"{"a":1} x"#,
            r#"{"a":-}"#,
            r#"{"a":.5}"#,
            r#"{"a":tru}"#,
            "{\"s\":\"x\u{1}\"}",
            r#"{"e":[1,2,3}"#,
            r#"{"a":1"#,
            r#"[1]"#,
        ] {
            assert!(run(text, &serde).is_err(), "{text}: serde accepted it");
            assert!(
                run(text, &fast).is_err(),
                "{text}: the fast reader accepted it"
            );
            assert!(run(text, &both).is_err(), "{text}");
        }
        // Values of another type than the schema says: the fast reader gives up, the serde
        // path names the first such column (a, n, b, s, e_0.. are columns 0, 1, 2, 3, 4..).
        for (text, col) in [
            (r#"{"a":"fast"}"#, 0),
            (r#"{"a":1,"n":1.5}"#, 1),
            (r#"{"n":9223372036854775808}"#, 1),
            (r#"{"b":1}"#, 2),
            (r#"{"s":5}"#, 3),
            (r#"{"e":[1,"x",3]}"#, 5),
            (r#"{"a":{"x":1}}"#, 0),
            (r#"{"b":[true]}"#, 2),
            // A fixed-length array longer than its schema says: its last column.
            (r#"{"e":[1,2,3,4]}"#, 6),
        ] {
            assert!(
                run(text, &fast).is_err(),
                "{text}: the fast reader accepted it"
            );
            let mut cols: Vec<ColData> = specs.iter().map(|s| ColData::new(s.kind, 1)).collect();
            cols.iter_mut().for_each(ColData::push_null);
            assert_eq!(
                read_message(text.as_bytes(), &tree, &mut cols).unwrap(),
                Some(col),
                "{text}"
            );
        }
    }
}
