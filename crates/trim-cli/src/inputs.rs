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
}
