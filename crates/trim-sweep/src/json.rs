//! A JSON object writer for the two messages a sweep writes millions of times.
//!
//! serde_json's generic serializer spends about as much time on field plumbing and string
//! escaping as on the numbers; here keys are static ASCII and numbers go straight through the
//! same formatters serde_json uses (`zmij` for f64, `itoa` for integers), so the bytes are the
//! same as `serde_json::to_vec` (a test checks that) at a fraction of the cost.

/// Appends one JSON object to a buffer, field by field.
pub(crate) struct Object<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
}

impl<'a> Object<'a> {
    pub(crate) fn new(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Self { out, first: true }
    }

    #[inline(always)]
    fn key(&mut self, key: &str) {
        debug_assert!(plain(key), "JSON key {key:?} needs escaping");
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.push(b'"');
        self.out.extend_from_slice(key.as_bytes());
        self.out.extend_from_slice(b"\":");
    }

    #[inline(always)]
    pub(crate) fn f64(&mut self, key: &str, v: f64) {
        self.key(key);
        push_f64(self.out, v);
    }

    #[inline(always)]
    pub(crate) fn u64(&mut self, key: &str, v: u64) {
        self.key(key);
        self.out
            .extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
    }

    #[inline(always)]
    pub(crate) fn bool(&mut self, key: &str, v: bool) {
        self.key(key);
        self.out
            .extend_from_slice(if v { b"true" } else { b"false" });
    }

    #[inline(always)]
    pub(crate) fn str(&mut self, key: &str, v: &str) {
        self.key(key);
        push_str(self.out, v);
    }

    /// An array of `n` objects under `key`, object `i` written by `each(i, object)`.
    pub(crate) fn objects(
        &mut self,
        key: &str,
        n: usize,
        mut each: impl FnMut(usize, &mut Object<'_>),
    ) {
        self.key(key);
        self.out.push(b'[');
        for i in 0..n {
            if i > 0 {
                self.out.push(b',');
            }
            let mut o = Object::new(self.out);
            each(i, &mut o);
            o.end();
        }
        self.out.push(b']');
    }

    #[inline(always)]
    pub(crate) fn f64s(&mut self, key: &str, v: &[f64]) {
        self.key(key);
        self.out.push(b'[');
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                self.out.push(b',');
            }
            push_f64(self.out, *x);
        }
        self.out.push(b']');
    }

    /// An array of numbers as [`Self::f64s`] writes it, where an element equal to the one
    /// before it, or its negative, copies that one's digits instead of formatting them again
    /// (the same bytes: shortest round-trip digits do not depend on the sign). For
    /// eigenvalues, which come in conjugate pairs: a third of a stability's numbers. Not for
    /// every array: on arrays without repeats the bookkeeping costs more than it saves.
    #[inline(always)]
    pub(crate) fn f64s_paired(&mut self, key: &str, v: &[f64]) {
        self.key(key);
        self.out.push(b'[');
        // The previous element's bits and where its text lies in `out`.
        let mut prev: Option<(u64, usize, usize)> = None;
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                self.out.push(b',');
            }
            let start = self.out.len();
            match prev {
                Some((bits, s, e)) if bits == x.to_bits() => self.out.extend_from_within(s..e),
                Some((bits, s, e)) if bits == (-x).to_bits() && x.is_finite() => {
                    if self.out[s] == b'-' {
                        self.out.extend_from_within(s + 1..e);
                    } else {
                        self.out.push(b'-');
                        self.out.extend_from_within(s..e);
                    }
                }
                _ => push_f64(self.out, *x),
            }
            prev = Some((x.to_bits(), start, self.out.len()));
        }
        self.out.push(b']');
    }

    pub(crate) fn u64s(&mut self, key: &str, v: impl Iterator<Item = u64>) {
        self.key(key);
        self.out.push(b'[');
        for (i, x) in v.enumerate() {
            if i > 0 {
                self.out.push(b',');
            }
            self.out
                .extend_from_slice(itoa::Buffer::new().format(x).as_bytes());
        }
        self.out.push(b']');
    }

    /// A string made of parts joined by `sep`; every part plain ASCII.
    pub(crate) fn joined<'s>(&mut self, key: &str, parts: impl Iterator<Item = &'s str>, sep: u8) {
        self.key(key);
        self.out.push(b'"');
        for (i, p) in parts.enumerate() {
            debug_assert!(plain(p), "JSON string {p:?} needs escaping");
            if i > 0 {
                self.out.push(sep);
            }
            self.out.extend_from_slice(p.as_bytes());
        }
        self.out.push(b'"');
    }

    pub(crate) fn end(self) {
        self.out.push(b'}');
    }
}

/// A message field: how it is written and what its schema says. The schema's type follows
/// from the Rust type, so a message's writer and its schema cannot disagree on it.
pub(crate) trait Field {
    /// Writes the field under `key`.
    fn write(&self, o: &mut Object<'_>, key: &str);
    /// The field's JSON Schema.
    fn schema(description: &str) -> serde_json::Value;
}

impl Field for f64 {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.f64(key, *self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "number", "description": d})
    }
}

impl Field for u64 {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.u64(key, *self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "integer", "minimum": 0, "description": d})
    }
}

impl Field for u32 {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.u64(key, u64::from(*self));
    }
    fn schema(d: &str) -> serde_json::Value {
        u64::schema(d)
    }
}

impl Field for bool {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.bool(key, *self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "boolean", "description": d})
    }
}

impl Field for &'static str {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.str(key, self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "string", "description": d})
    }
}

impl Field for String {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.str(key, self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "string", "description": d})
    }
}

impl<const N: usize> Field for [f64; N] {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.f64s(key, self);
    }
    fn schema(d: &str) -> serde_json::Value {
        serde_json::json!({"type": "array", "items": {"type": "number"}, "minItems": N, "maxItems": N, "description": d})
    }
}

/// N numbers that come in runs of equal or opposite values (eigenvalues' real and imaginary
/// parts, conjugate pairs adjacent): in JSON and its schema an array of N numbers, as
/// `[f64; N]`, written with a repeated or negated value's digits copied instead of formatted
/// again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired<const N: usize>(pub [f64; N]);

impl<const N: usize> serde::Serialize for Paired<N> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        self.0.as_slice().serialize(ser)
    }
}

impl<const N: usize> Field for Paired<N> {
    fn write(&self, o: &mut Object<'_>, key: &str) {
        o.f64s_paired(key, &self.0);
    }
    fn schema(d: &str) -> serde_json::Value {
        <[f64; N] as Field>::schema(d)
    }
}

/// No byte that JSON would escape.
fn plain(s: &str) -> bool {
    s.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\')
}

fn push_str(out: &mut Vec<u8>, v: &str) {
    if plain(v) {
        out.push(b'"');
        out.extend_from_slice(v.as_bytes());
        out.push(b'"');
    } else {
        serde_json::to_writer(&mut *out, v).expect("writing a string into a Vec");
    }
}

/// As serde_json: shortest round-trip digits, `null` for NaN and ±∞.
#[inline(always)]
fn push_f64(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_serde_json() {
        #[derive(serde::Serialize)]
        struct S<'a> {
            a: f64,
            b: u64,
            c: bool,
            d: &'a str,
            e: [f64; 3],
            f: Vec<u64>,
            g: [f64; 9],
        }
        for (a, d) in [
            (0.1, "real"),
            (-1.5e-300, "a \"quoted\" \\ name"),
            (f64::NAN, "tab\there"),
            (f64::INFINITY, ""),
            (123456789.0, "ü"),
            (-0.0, "x"),
        ] {
            let s = S {
                a,
                b: u64::MAX,
                c: a > 0.0,
                d,
                e: [a, 1e21, 5e-324],
                f: vec![0, 7, 12],
                // Repeats and negations, as in conjugate pairs (copied digits).
                g: [a, a, -a, -a, 0.0, -0.0, 1e21, -1e21, a],
            };
            let mut out = Vec::new();
            let mut o = Object::new(&mut out);
            o.f64("a", s.a);
            o.u64("b", s.b);
            o.bool("c", s.c);
            o.str("d", s.d);
            o.f64s("e", &s.e);
            o.u64s("f", s.f.iter().copied());
            o.f64s_paired("g", &s.g);
            o.end();
            assert_eq!(
                String::from_utf8(out).unwrap(),
                serde_json::to_string(&s).unwrap()
            );
        }
    }
}
