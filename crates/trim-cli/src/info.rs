//! `trim-mcap info FILE.mcap [--json]`: what an MCAP file holds, like `mcap info`: header,
//! message count and time range, compression, channels with their schema and message count,
//! metadata and attachments. Reads the summary section; a file without one (or a truncated file)
//! is an error naming the file (exit 1).
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Args;
use serde_json::json;

use crate::exit::{CliError, EXIT_OK};

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The MCAP file.
    file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

fn time_s(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// Reads every record of the data section and checks every chunk (decompressed, CRC): a
/// damaged file is an error here, not a summary that looks whole.
fn verify(path: &std::path::Path) -> Result<(), CliError> {
    let opts = trim_analytics::loader::LoadOptions {
        // No topic is parsed: only the records and the chunks are checked.
        topics: Some(Vec::new()),
        ..Default::default()
    };
    let reports = trim_analytics::loader::for_each_batch(&[path.to_path_buf()], &opts, |_, _| {
        Ok::<(), std::convert::Infallible>(())
    })
    .map_err(CliError::error)?;
    match reports.first().and_then(|r| r.lost.as_ref()) {
        Some(loss) => Err(CliError::error(anyhow!(
            "{}: damaged: {loss}",
            path.display()
        ))),
        None => Ok(()),
    }
}

pub fn run(a: InfoArgs) -> Result<u8, CliError> {
    verify(&a.file)?;
    let name = a.file.display().to_string();
    let map = trim_analytics::loader::Input::open(&a.file)
        .with_context(|| format!("{name}: cannot read"))?;
    let doc = describe(&name, &map)?;
    let mut out = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(&mut out, &doc)?;
        writeln!(out)?;
    } else {
        print_text(&mut out, &doc)?;
    }
    Ok(EXIT_OK)
}

/// What the file `name` (its bytes `buf`) holds, from its header and summary section: the
/// JSON document of `info --json`.
fn describe(name: &str, buf: &[u8]) -> Result<serde_json::Value, CliError> {
    let bad = |what: String| CliError::error(anyhow!("{name}: not a complete MCAP file ({what})"));
    if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
        return Err(bad("no MCAP magic at the start".into()));
    }
    let mut header = ("".to_string(), "".to_string());
    if let Ok(mut lin) = mcap::read::LinearReader::new(buf) {
        if let Some(Ok(mcap::records::Record::Header(h))) = lin.next() {
            header = (h.profile, h.library);
        }
    }
    // The crate sizes allocations by the length fields inside records: checked first.
    if let Err((at, e)) = trim_analytics::lengths::check_file(buf) {
        return Err(bad(format!("record at byte {at}: {e}")));
    }
    let summary = mcap::Summary::read(buf).map_err(|e| bad(format!("{e}; truncated?")))?;
    let summary = summary.ok_or_else(|| bad("no summary section".into()))?;
    let stats = summary.stats.clone();
    let mut schemas: BTreeMap<u16, (String, String)> = BTreeMap::new();
    for (id, s) in &summary.schemas {
        schemas.insert(*id, (s.name.clone(), s.encoding.clone()));
    }
    let counts = stats
        .as_ref()
        .map(|s| s.channel_message_counts.clone())
        .unwrap_or_default();
    let mut ids: Vec<_> = summary.channels.keys().copied().collect();
    ids.sort_unstable();
    let channels: Vec<serde_json::Value> = ids
        .iter()
        .map(|id| {
            let c = &summary.channels[id];
            let (sname, senc) = c
                .schema
                .as_ref()
                .map(|s| (s.name.clone(), s.encoding.clone()))
                .unwrap_or_default();
            json!({
                "id": id, "topic": c.topic, "message_encoding": c.message_encoding,
                "schema_name": sname, "schema_encoding": senc,
                "message_count": counts.get(id).copied().unwrap_or(0),
            })
        })
        .collect();
    let compression = compression_of(&summary);
    let mut metadata = serde_json::Map::new();
    for mi in &summary.metadata_indexes {
        let m = mcap::read::metadata(buf, mi)
            .map_err(|e| bad(format!("metadata `{}`: {e}", mi.name)))?;
        metadata.insert(m.name.clone(), json!(m.metadata));
    }
    let attachments: Vec<serde_json::Value> = summary
        .attachment_indexes
        .iter()
        .map(|ai| json!({"name": ai.name, "media_type": ai.media_type, "size_bytes": ai.data_size}))
        .collect();
    let (start, end) = stats
        .as_ref()
        .map_or((0, 0), |s| (s.message_start_time, s.message_end_time));
    Ok(json!({
        "file": name,
        "size_bytes": buf.len(),
        "profile": header.0,
        "library": header.1,
        "message_count": stats.as_ref().map_or(0, |s| s.message_count),
        "start_time_ns": start,
        "end_time_ns": end,
        "duration_s": time_s(end.saturating_sub(start)),
        "chunk_count": summary.chunk_indexes.len(),
        "compression": compression.iter().map(|(k, v)| json!({"compression": k, "chunks": v.0, "compressed_bytes": v.1, "uncompressed_bytes": v.2})).collect::<Vec<_>>(),
        "schemas": schemas.iter().map(|(id, (n, e))| json!({"id": id, "name": n, "encoding": e})).collect::<Vec<_>>(),
        "channels": channels,
        "metadata": metadata,
        "attachments": attachments,
    }))
}

/// Per compression, (chunks, compressed bytes, uncompressed bytes).
fn compression_of(summary: &mcap::Summary) -> BTreeMap<String, (u64, u64, u64)> {
    let mut compression: BTreeMap<String, (u64, u64, u64)> = BTreeMap::new();
    for ci in &summary.chunk_indexes {
        let e = compression
            .entry(if ci.compression.is_empty() {
                "none".into()
            } else {
                ci.compression.clone()
            })
            .or_default();
        e.0 += 1;
        e.1 += ci.compressed_size;
        e.2 += ci.uncompressed_size;
    }
    compression
}

/// The channel table of the text form: id, topic, messages, schema and encodings.
fn print_channels(out: &mut impl Write, channels: &[serde_json::Value]) -> std::io::Result<()> {
    let s = |v: &serde_json::Value| v.as_str().unwrap_or("").to_string();
    writeln!(out, "channels:")?;
    let width = channels
        .iter()
        .map(|c| s(&c["topic"]).len())
        .max()
        .unwrap_or(0);
    for c in channels {
        writeln!(
            out,
            "  ({:>2}) {:<width$}  {:>10} msgs  {} [{}] / {}",
            c["id"],
            s(&c["topic"]),
            c["message_count"],
            s(&c["schema_name"]),
            s(&c["schema_encoding"]),
            s(&c["message_encoding"])
        )?;
    }
    Ok(())
}

/// The text form of [`describe`]'s document.
fn print_text(out: &mut impl Write, doc: &serde_json::Value) -> std::io::Result<()> {
    let s = |v: &serde_json::Value| v.as_str().unwrap_or("").to_string();
    let n = |v: &serde_json::Value| v.as_u64().unwrap_or(0);
    let list = |k: &str| doc[k].as_array().cloned().unwrap_or_default();
    let (start, end) = (n(&doc["start_time_ns"]), n(&doc["end_time_ns"]));
    writeln!(
        out,
        "file:        {} ({:.1} MB)",
        s(&doc["file"]),
        n(&doc["size_bytes"]) as f64 / 1e6
    )?;
    writeln!(out, "library:     {}", s(&doc["library"]))?;
    let profile = s(&doc["profile"]);
    let profile = if profile.is_empty() {
        "(none)".to_string()
    } else {
        profile
    };
    writeln!(out, "profile:     {profile}")?;
    writeln!(out, "messages:    {}", doc["message_count"])?;
    writeln!(
        out,
        "time:        {:.3} s to {:.3} s (duration {:.3} s)",
        time_s(start),
        time_s(end),
        time_s(end.saturating_sub(start))
    )?;
    writeln!(out, "chunks:      {}", doc["chunk_count"])?;
    for c in list("compression") {
        let (k, chunks) = (s(&c["compression"]), n(&c["chunks"]));
        let (cz, u) = (n(&c["compressed_bytes"]), n(&c["uncompressed_bytes"]));
        let ratio = if cz > 0 { u as f64 / cz as f64 } else { 1.0 };
        writeln!(
            out,
            "  {k}: {chunks} chunks, {:.1} MB → {:.1} MB ({ratio:.1}×)",
            u as f64 / 1e6,
            cz as f64 / 1e6
        )?;
    }
    print_channels(out, &list("channels"))?;
    let attachments = list("attachments");
    writeln!(out, "attachments: {}", attachments.len())?;
    for at in &attachments {
        writeln!(
            out,
            "  {} ({}, {} bytes)",
            s(&at["name"]),
            s(&at["media_type"]),
            at["size_bytes"]
        )?;
    }
    let metadata = doc["metadata"].as_object().cloned().unwrap_or_default();
    writeln!(out, "metadata:    {}", metadata.len())?;
    for (k, v) in &metadata {
        writeln!(out, "  {k}:")?;
        for (mk, mv) in v.as_object().into_iter().flatten() {
            let text = mv.as_str().unwrap_or("");
            let one_line = text.lines().next().unwrap_or("");
            let more = if text.lines().count() > 1 { " …" } else { "" };
            writeln!(out, "    {mk}: {one_line}{more}")?;
        }
    }
    Ok(())
}
