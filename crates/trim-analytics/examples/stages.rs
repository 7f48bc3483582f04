//! Memory and time of reading a file three ways, to compare: `stream` (the mcap crate's
//! `MessageStream`), `summary` (its summary section only), `load` (our loader).
//! `cargo run --release -p trim-analytics --example stages FILE [stream|summary|load]`
fn main() {
    let path = std::env::args().nth(1).expect("file");
    let what = std::env::args().nth(2).unwrap_or_else(|| "load".into());
    let t = std::time::Instant::now();
    match what.as_str() {
        "stream" => {
            let f = std::fs::File::open(&path).unwrap();
            #[allow(unsafe_code, reason = "read-only mapping in a diagnostic example")]
            // SAFETY: read-only.
            let map = unsafe { memmap2::Mmap::map(&f) }.unwrap();
            let mut n = 0usize;
            for m in mcap::MessageStream::new_with_options(
                &map,
                mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs,
            )
            .unwrap()
            {
                n += m.unwrap().data.len();
            }
            println!("stream: {n} bytes");
        }
        "summary" => {
            let f = std::fs::File::open(&path).unwrap();
            #[allow(unsafe_code, reason = "read-only mapping in a diagnostic example")]
            // SAFETY: read-only.
            let map = unsafe { memmap2::Mmap::map(&f) }.unwrap();
            let s = mcap::Summary::read(&map).unwrap();
            println!("summary: {}", s.is_some());
        }
        _ => {
            let mut rows = 0;
            trim_analytics::loader::for_each_batch(&[path.into()], &Default::default(), |_, df| {
                rows += df.height();
                Ok::<(), std::convert::Infallible>(())
            })
            .unwrap();
            println!("load: {rows} rows");
        }
    }
    println!("{:.2} s", t.elapsed().as_secs_f64());
}
