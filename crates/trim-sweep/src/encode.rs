//! One task of a sweep: solve a range of grid lines and lay out every message of them
//! (points, branch trims, the viz channels) as Message records in chunks.

use serde::Serialize;
use trim_solver::mach::MachSolver;
use trim_solver::stability::{Stability, StabilityAnalyzer};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::{Aircraft, Root, RootStatus};

use crate::branches::NS_PER_POINT;
use crate::branches::{branch_count, speed_distance, track, track_by, ChannelIds};
use crate::events::{Crossing, EventKind, EventMessage};
use crate::messages::{write_trim_with_stability, PointMessage, StabilityFields, TrimMessage};
use crate::spec::Mode;
use crate::viz;
use crate::writer::{self, ChunkBuilder};

/// A task's output: its chunks, in grid order, and its counts.
pub(crate) struct Encoded {
    /// The task's messages in chunks.
    pub(crate) chunks: Vec<ChunkBuilder>,
    pub(crate) messages: u64,
    pub(crate) points: u64,
    pub(crate) real: u64,
    pub(crate) without: u64,
    pub(crate) failed: u64,
    /// Real trims whose stability could not be computed.
    pub(crate) stability_failures: u64,
    pub(crate) events: u64,
}

/// Where the real count changes between `a` (count `n_a`) and `b`: bisection on
/// `count_at` (ten steps), the midpoint of the final bracket.
fn count_change_location(
    mut count_at: impl FnMut(f64) -> u32,
    (a, n_a): (f64, u32),
    b: f64,
) -> f64 {
    let (mut lo, mut hi) = (a, b);
    for _ in 0..10 {
        let m = 0.5 * (lo + hi);
        if count_at(m) == n_a {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// The real root of `roots` nearest `near` in e3.
fn nearest_real(roots: &[Root], near: &Root) -> Option<Root> {
    // e3 tells Mach roots apart; (‖v‖/v_c, ψ̇v_c/g) the subsonic ones, which share e3.
    let d = |r: &Root| {
        (0..3).map(|i| (r.e3[i] - near.e3[i]).powi(2)).sum::<f64>()
            + (r.speed_ratio - near.speed_ratio).powi(2)
            + (r.turn_rate_ratio - near.turn_rate_ratio).powi(2)
    };
    roots
        .iter()
        .filter(|r| r.is_real())
        .min_by(|a, b| d(a).total_cmp(&d(b)))
        .copied()
}

/// The eigenvalue events between two neighbouring points of one branch. Each is located where
/// the crossing eigenvalue, tracked by its eigenvector, is interpolated to zero; where no
/// eigenvalue can be tracked across, by bisection on `refine` (the branch's stability at an
/// axis value in between, ten steps), the midpoint only when that cannot follow the branch.
fn eigen_events(
    mode: Mode,
    branch: usize,
    (g0, v0, c0): (u64, f64, &Crossing),
    (g1, v1, c1): (u64, f64, &Crossing),
    refine: &mut dyn FnMut(f64) -> Option<Crossing>,
) -> Vec<EventMessage> {
    let mut out = Vec::new();
    let mut add = |kind: EventKind, location: f64| {
        out.push(EventMessage {
            kind: kind.name(),
            kind_code: kind as u32,
            grid_index_before: g0,
            grid_index_after: g1,
            axis: mode.param_fields()[3],
            value_before: v0,
            value_after: v1,
            location,
            on_branch: true,
            branch: branch as u32,
            real_count_before: 0,
            real_count_after: 0,
        })
    };
    // Bisection between the two points on "the event lies between c0 and c": `which` picks
    // the static (0) or Hopf (1) part of `crossings`.
    let mut bisect = |which: usize| -> f64 {
        let (mut lo, mut hi) = (v0, v1);
        for _ in 0..10 {
            let m = 0.5 * (lo + hi);
            let Some(cm) = refine(m) else { break };
            let c = c0.crossings(&cm);
            if [c.0, c.1][which] {
                hi = m;
            } else {
                lo = m;
            }
        }
        0.5 * (lo + hi)
    };
    let (real, hopf) = c0.crossings(c1);
    if real {
        let at = c0.fold_location(c1, v0, v1).unwrap_or_else(|| bisect(0));
        add(EventKind::StaticFold, at);
    }
    if hopf {
        let at = c0.hopf_location(c1, v0, v1).unwrap_or_else(|| bisect(1));
        add(EventKind::Hopf, at);
    }
    out
}

/// What a user should know about a point, for `/viz/log`: the most severe of a failed root,
/// a degenerate point, a near-double root, no real trim.
fn notable(roots: &[Root]) -> Option<(u8, &'static str)> {
    if roots.iter().any(|r| is_failure(r.status)) {
        return Some((viz::level::ERROR, "a root failed its check"));
    }
    if roots.iter().any(|r| {
        matches!(
            r.status,
            RootStatus::RankDeficientK | RootStatus::RankDeficientG | RootStatus::Continuum
        )
    }) {
        return Some((
            viz::level::WARNING,
            "degenerate point: rank-deficient or a continuum of trims",
        ));
    }
    if roots.iter().any(|r| r.near_double_root) {
        return Some((viz::level::WARNING, "near-double root"));
    }
    if !roots.iter().any(|r| r.is_real()) {
        return Some((viz::level::INFO, "no real trim"));
    }
    None
}

pub(crate) fn is_failure(s: RootStatus) -> bool {
    matches!(
        s,
        RootStatus::ResidualTooLarge | RootStatus::NoConvergence | RootStatus::ModelOutOfRange
    )
}

/// The stabilities of one line's real trims, in grid and branch order, evaluated two by two
/// ([`StabilityAnalyzer::analyze_pair_into`]: the same results as one by one, faster).
#[derive(Default)]
struct LineStabilities {
    /// One per real trim of the line (grown to the longest line's count, then reused: their
    /// mode lists allocate once).
    slots: Vec<Stability>,
    /// Whether slot j holds a stability (its trim's evaluation succeeded).
    ok: Vec<bool>,
}

impl LineStabilities {
    /// Evaluates every real trim among `roots`.
    fn analyze(&mut self, st: &mut StabilityAnalyzer, roots: &[Root]) {
        self.ok.clear();
        let mut trims = roots.iter().filter(|r| r.is_real());
        let mut j = 0;
        while let Some(a) = trims.next() {
            let b = trims.next();
            let need = j + 1 + b.is_some() as usize;
            if self.slots.len() < need {
                self.slots.resize_with(need, Stability::default);
            }
            let (sa, rest) = self.slots[j..].split_first_mut().expect("a slot");
            match b {
                Some(b) => {
                    let [ra, rb] = st.analyze_pair_into([a, b], [sa, &mut rest[0]]);
                    self.ok.extend([ra.is_ok(), rb.is_ok()]);
                }
                None => self.ok.push(st.analyze_into(a, sa).is_ok()),
            }
            j = need;
        }
    }

    /// The stability of the line's j-th real trim, if its evaluation succeeded.
    fn get(&self, j: usize) -> Option<&Stability> {
        self.ok
            .get(j)
            .copied()
            .unwrap_or(false)
            .then(|| &self.slots[j])
    }
}

/// Solves `lines` of the grid and lays out their messages in chunks of about
/// [`writer::CHUNK_BYTES`]; chunk boundaries depend on the lines alone.
pub(crate) fn encode_lines(
    acs: &[Aircraft],
    mode: Mode,
    axes: &[Vec<f64>; 4],
    lines: std::ops::Range<u64>,
    channels: &ChannelIds,
    spare: &writer::Spare,
) -> Encoded {
    let n_last = axes[3].len() as u64;
    let dims = [
        axes[0].len() as u64,
        axes[1].len() as u64,
        axes[2].len() as u64,
    ];
    // The altitude, when swept, is the outermost axis: each of its values has this many lines.
    let lines_per_altitude = dims[0] * dims[1] * dims[2];
    let mut enc = Encoded {
        chunks: Vec::new(),
        messages: 0,
        points: 0,
        real: 0,
        without: 0,
        failed: 0,
        stability_failures: 0,
        events: 0,
    };
    // Message records go straight into the chunk's buffer (allocated once per chunk).
    let ids = channels.table_len();
    let mut chunk = ChunkBuilder::new(ids, spare);
    let push = |chunk: &mut ChunkBuilder, channel: u16, t: u64, write: &dyn Fn(&mut Vec<u8>)| {
        chunk.message(channel, t, write);
    };
    let cells = acs[0].cell_count();
    let n = branch_count(mode, &acs[0]);
    let per_cell = n / cells.max(1);
    let mut roots = vec![
        Root::undefined(
            RootStatus::InvalidInput,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN
        );
        n
    ];
    // Solvers of the current altitude (rebuilt when a line starts a new one).
    let mut current: Option<usize> = None;
    let mut sub: Option<SubsonicSolver> = None;
    let mut mach: Option<MachSolver> = None;
    let mut stab: Option<StabilityAnalyzer> = None;
    // A line's roots (n per point) and Mach numbers, and its trims' stabilities: buffers
    // reused from line to line (no allocation per trim).
    let mut line_roots: Vec<Root> = Vec::new();
    let mut line_mach: Vec<f64> = Vec::new();
    let mut stabilities = LineStabilities::default();
    // The subsonic airflow of every cell at the line's (α, β), and the previous point's roots
    // (tracked when a cell has four).
    let mut airflow: Option<((u64, u64), Vec<trim_solver::subsonic::Airflow>)> = None;
    let mut prev_sub: Vec<Root> = Vec::with_capacity(n);
    let mut scratch = roots.clone();
    let mut prev: Vec<[Root; 8]> = Vec::with_capacity(cells);
    // Per branch, its last point on this line with a stability: (grid index, axis value, facts).
    let mut prev_branch: Vec<Option<(u64, f64, Crossing)>> = vec![None; n];
    for line in lines {
        let ia = (line / lines_per_altitude) as usize;
        let ac = &acs[ia.min(acs.len() - 1)];
        if current != Some(ia) {
            current = Some(ia);
            airflow = None;
            if channels.stability {
                stab = Some(StabilityAnalyzer::new(ac));
            }
            match mode {
                Mode::Subsonic => {
                    sub = Some(SubsonicSolver::new(ac).expect("checked before the sweep"))
                }
                Mode::Mach => mach = Some(MachSolver::new(ac)),
            }
        }
        let local = line % lines_per_altitude;
        let i2 = local % dims[2];
        let i1 = (local / dims[2]) % dims[1];
        let i0 = local / (dims[2] * dims[1]);
        prev.clear();
        prev_sub.clear();
        prev_branch.iter_mut().for_each(|b| *b = None);
        let point = |i3: u64| {
            [
                axes[0][i0 as usize],
                axes[1][i1 as usize],
                axes[2][i2 as usize],
                axes[3][i3 as usize],
            ]
        };
        // The line solved first (its n roots per point into `line_roots`), then the stability
        // of its trims two by two, then its messages laid out point by point.
        line_roots.clear();
        line_mach.clear();
        for i3 in 0..n_last {
            let p = point(i3);
            match mode {
                Mode::Subsonic => {
                    let s = sub.as_mut().expect("subsonic solver");
                    if airflow.as_ref().map(|a| a.0) != Some((i0, i1)) {
                        let mut afs = airflow.take().map(|a| a.1).unwrap_or_default();
                        s.prepare_all(p[0], p[1], &mut afs);
                        airflow = Some(((i0, i1), afs));
                    }
                    let afs = &airflow.as_ref().expect("just set").1;
                    s.solve_all_at(afs, p[2], p[3], &mut scratch[..n]);
                    // Two roots per cell keep the sheet order (larger (‖v‖/v_c)² first); four
                    // (engine momentum) follow the previous point's by nearest (‖v‖, ψ̇).
                    if per_cell == 4 && !prev_sub.is_empty() {
                        for c in 0..cells {
                            let r = c * 4..c * 4 + 4;
                            let (pr, cur) = (&prev_sub[r.clone()], &scratch[r.clone()]);
                            track_by(pr, cur, &mut roots[r], speed_distance);
                        }
                    } else {
                        roots[..n].copy_from_slice(&scratch[..n]);
                    }
                    prev_sub.clear();
                    prev_sub.extend_from_slice(&roots[..n]);
                    line_mach.push(f64::NAN);
                }
                Mode::Mach => {
                    let s = mach.as_mut().expect("mach solver");
                    // Branches 8k..8k+8 are cell k's roots, tracked within the cell.
                    let sols = s.solve_cells(p[0], p[1], p[2], p[3]);
                    for (k, sol) in sols.iter().enumerate() {
                        let tracked = match prev.get(k) {
                            Some(pr) => track(pr, &sol.roots),
                            None => sol.roots,
                        };
                        roots[8 * k..8 * k + 8].copy_from_slice(&tracked);
                        if k < prev.len() {
                            prev[k] = tracked;
                        } else {
                            prev.push(tracked);
                        }
                    }
                    line_mach.push(ac.mach(p[0]));
                }
            }
            line_roots.extend_from_slice(&roots[..n]);
        }
        if let Some(st) = stab.as_mut() {
            stabilities.analyze(st, &line_roots);
        }
        let mut next_trim = 0;
        let mut prev_point: Option<(u64, f64, u32)> = None;
        for i3 in 0..n_last {
            let gi = line * n_last + i3;
            let t = gi * NS_PER_POINT;
            let p = point(i3);
            let mach_number = line_mach[i3 as usize];
            let roots = &line_roots[i3 as usize * n..(i3 as usize + 1) * n];
            let real = roots[..n].iter().filter(|r| r.is_real()).count() as u32;
            // Branches without a real trim here break their line of eigenvalue events.
            for (k, r) in roots[..n].iter().enumerate() {
                if !r.is_real() {
                    prev_branch[k] = None;
                }
            }
            let point = PointMessage {
                grid_index: gi,
                mode,
                params: p,
                altitude_m: ac.altitude_m,
                roots: &roots[..n],
            };
            push(&mut chunk, channels.points, t, &|out| point.write_json(out));
            for (k, r) in roots[..n].iter().enumerate() {
                if r.is_real() {
                    let m = if mode == Mode::Mach {
                        mach_number
                    } else {
                        ac.mach(r.airspeed_mps)
                    };
                    let msg = TrimMessage::new(gi, k as u32, mode, r, m);
                    match stab {
                        Some(_) => {
                            let s = stabilities.get(next_trim);
                            next_trim += 1;
                            enc.stability_failures += s.is_none() as u64;
                            let fields = StabilityFields::new(s);
                            push(&mut chunk, channels.branches[k], t, &|out| {
                                write_trim_with_stability(&msg, &fields, out)
                            });
                            // Eigenvalue events against this branch's previous point.
                            let now = s.map(|s| (gi, p[3], Crossing::of(s)));
                            if let (Some(events), Some((g0, v0, c0)), Some((_, v1, c1))) =
                                (channels.events, prev_branch[k], now)
                            {
                                // The branch's trim and its stability at x between the two
                                // points, followed from this point's trim by nearest e3: the
                                // bisection an event falls back on.
                                let mut near = *r;
                                let mut refine = |x: f64| -> Option<Crossing> {
                                    let found = match mode {
                                        Mode::Subsonic => {
                                            let s = sub.as_mut()?;
                                            let cell = k / per_cell;
                                            let af = &airflow.as_ref()?.1[cell..cell + 1];
                                            let mut buf = [near; 4];
                                            s.solve_all_at(af, p[2], x, &mut buf[..per_cell]);
                                            nearest_real(&buf[..per_cell], &near)
                                        }
                                        Mode::Mach => {
                                            let s = mach.as_mut()?;
                                            let sol = s.solve_cell(p[0], p[1], p[2], x, k / 8);
                                            nearest_real(&sol.roots, &near)
                                        }
                                    }?;
                                    near = found;
                                    let st = stab.as_mut()?.analyze(&found).ok()?;
                                    Some(Crossing::of(&st))
                                };
                                for ev in
                                    eigen_events(mode, k, (g0, v0, &c0), (gi, v1, &c1), &mut refine)
                                {
                                    push(&mut chunk, events, t, &|out| ev.write_json(out));
                                    enc.events += 1;
                                }
                            }
                            prev_branch[k] = now;
                        }
                        None => push(&mut chunk, channels.branches[k], t, &|out| {
                            msg.write_json(out)
                        }),
                    }
                    if let Some(v) = &channels.viz {
                        let tf = viz::frame_transform(t, k, r);
                        push(&mut chunk, v.attitude[k], t, &|out| serde_write(&tf, out));
                        let sc = viz::scene_update(t, k, r);
                        push(&mut chunk, v.helix[k], t, &|out| serde_write(&sc, out));
                    }
                }
            }
            if let Some(v) = &channels.viz {
                if let Some((level, what)) = notable(&roots[..n]) {
                    let names: Vec<&str> = roots[..n].iter().map(|r| r.status.name()).collect();
                    let text = format!(
                        "grid point {gi} {:?}: {what} (roots: {})",
                        p,
                        names.join(", ")
                    );
                    let log = viz::log(t, level, &text);
                    push(&mut chunk, v.log, t, &|out| serde_write(&log, out));
                }
            }
            if let (Some(events), Some((g0, v0, n0))) = (channels.events, prev_point) {
                if n0 != real {
                    // Located by bisection on the real count, each step one closed-form solve
                    // at the point's other coordinates (ten steps: 1/2048 of the grid step).
                    let count_at = |x: f64| -> u32 {
                        match mode {
                            Mode::Subsonic => {
                                let (s, af) = (sub.as_mut(), airflow.as_ref());
                                match (s, af) {
                                    (Some(s), Some((_, afs))) => {
                                        s.solve_all_at(afs, p[2], x, &mut scratch[..n]);
                                        scratch[..n].iter().filter(|r| r.is_real()).count() as u32
                                    }
                                    _ => n0,
                                }
                            }
                            Mode::Mach => match mach.as_mut() {
                                Some(s) => s
                                    .solve_cells(p[0], p[1], p[2], x)
                                    .iter()
                                    .map(|c| c.real_count() as u32)
                                    .sum(),
                                None => n0,
                            },
                        }
                    };
                    let location = count_change_location(count_at, (v0, n0), p[3]);
                    let ev = EventMessage {
                        kind: EventKind::RealCountChange.name(),
                        kind_code: EventKind::RealCountChange as u32,
                        grid_index_before: g0,
                        grid_index_after: gi,
                        axis: mode.param_fields()[3],
                        value_before: v0,
                        value_after: p[3],
                        location,
                        on_branch: false,
                        branch: 0,
                        real_count_before: n0,
                        real_count_after: real,
                    };
                    push(&mut chunk, events, t, &|out| ev.write_json(out));
                    enc.events += 1;
                }
            }
            prev_point = Some((gi, p[3], real));
            enc.points += 1;
            if chunk.len() >= writer::CHUNK_BYTES {
                enc.chunks
                    .push(std::mem::replace(&mut chunk, ChunkBuilder::new(ids, spare)));
            }
            enc.real += real as u64;
            enc.without += (real == 0) as u64;
            enc.failed += roots[..n].iter().any(|r| is_failure(r.status)) as u64;
        }
    }
    if !chunk.is_empty() {
        enc.chunks.push(chunk);
    }
    enc.messages = enc
        .chunks
        .iter()
        .map(|c| c.counts().map(u64::from).sum::<u64>())
        .sum();
    enc
}

/// The viz messages, written at most a few per point, go through serde.
fn serde_write<T: Serialize>(msg: &T, out: &mut Vec<u8>) {
    // Writing plain structs of numbers and strings into a Vec cannot fail.
    serde_json::to_writer(&mut *out, msg).expect("serialising a message");
}
