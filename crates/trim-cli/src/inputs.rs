//! The input files of `analyze`: folders and `*` patterns expanded into MCAP files.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// Expands arguments into MCAP files: a folder gives its `*.mcap` files (sorted), a path with
/// `*` is matched against its folder's entries, anything else is taken as a file.
pub fn expand_inputs(args: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        let s = a.display().to_string();
        if a.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(a)
                .with_context(|| format!("{s}: cannot list the folder"))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .collect();
            v.sort();
            if v.is_empty() {
                anyhow::bail!("{s}: folder holds no .mcap files");
            }
            out.extend(v);
        } else if s.contains('*') && !a.exists() {
            let dir = a
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let pat = a
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
                .with_context(|| format!("{s}: cannot list the folder"))?
                .filter_map(|e| e.ok())
                .filter(|e| glob_match(&pat, &e.file_name().to_string_lossy()))
                .map(|e| e.path())
                .collect();
            v.sort();
            if v.is_empty() {
                anyhow::bail!("{s}: pattern matches no file");
            }
            out.extend(v);
        } else {
            out.push(a.clone());
        }
    }
    // The same file named twice (directly, through its folder or a pattern) is read once.
    let mut seen = std::collections::BTreeSet::new();
    out.retain(|p| seen.insert(std::fs::canonicalize(p).unwrap_or_else(|_| p.clone())));
    Ok(out)
}

fn glob_match(pat: &str, name: &str) -> bool {
    // `*` matches any run of characters; everything else literally.
    let parts: Vec<&str> = pat.split('*').collect();
    if parts.len() == 1 {
        return pat == name;
    }
    let mut rest = name;
    if !rest.starts_with(parts[0]) {
        return false;
    }
    rest = &rest[parts[0].len()..];
    for (i, p) in parts.iter().enumerate().skip(1) {
        if i == parts.len() - 1 {
            return rest.ends_with(p);
        }
        match rest.find(p) {
            Some(k) => rest = &rest[k + p.len()..],
            None => return false,
        }
    }
    true
}

/// The largest input file (sweep, model or limits file) read: the F-16's model, every table
/// included, is a few hundred kilobytes.
pub const MAX_INPUT_FILE_BYTES: u64 = 16 << 20;

/// Reads a text input (`what`: "sweep file", ...), refusing one over
/// [`MAX_INPUT_FILE_BYTES`] before reading it.
pub fn read_text(path: &Path, what: &str) -> anyhow::Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path)
        .with_context(|| format!("{}: cannot read {what}", path.display()))?;
    let mut text = String::new();
    // One byte more than the cap, to tell a file at the cap from a larger one.
    f.take(MAX_INPUT_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .with_context(|| format!("{}: cannot read {what} (not UTF-8 text?)", path.display()))?;
    if text.len() as u64 > MAX_INPUT_FILE_BYTES {
        anyhow::bail!(
            "{}: {what} larger than {} MiB; input files are limited to that",
            path.display(),
            MAX_INPUT_FILE_BYTES >> 20
        );
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("shard-*.mcap", "shard-3.mcap"));
        assert!(!glob_match("shard-*.mcap", "shard-3.mcap.tmp"));
        assert!(glob_match("*", "x"));
        assert!(glob_match("a*b*c", "aXbYc"));
        assert!(!glob_match("a*b*c", "aXbY"));
    }

    #[test]
    fn a_file_named_twice_is_read_once() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.mcap");
        std::fs::write(&f, b"x").unwrap();
        std::fs::write(dir.path().join("b.mcap"), b"x").unwrap();
        let pat = dir.path().join("*.mcap");
        let got = expand_inputs(&[f.clone(), dir.path().to_path_buf(), pat, f.clone()]).unwrap();
        assert_eq!(got, vec![f, dir.path().join("b.mcap")]);
    }

    #[test]
    fn large_inputs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.toml");
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(MAX_INPUT_FILE_BYTES + 1).unwrap();
        let e = read_text(&p, "sweep file").unwrap_err().to_string();
        assert!(e.contains("larger than 16 MiB"), "{e}");
        std::fs::write(&p, "mode = 1\n").unwrap();
        assert_eq!(read_text(&p, "sweep file").unwrap(), "mode = 1\n");
    }
}
