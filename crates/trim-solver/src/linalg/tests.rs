//! The hand-written steps against faer and known answers.

use super::*;

/// A reproducible stream of numbers uniform in [−1, 1) (a 64-bit LCG from `seed`).
pub(super) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

#[test]
fn kernel_matches_faer_svd() {
    let mut ws = Workspace::new();
    let mut rnd = uniform(7);
    for _ in 0..1000 {
        let k = [[rnd(), rnd(), rnd(), rnd()], [rnd(), rnd(), rnd(), rnd()]];
        let (a, sig) = kernel_2x4(&k);
        // K A = 0 and AᵀA = I.
        for c in 0..2 {
            for r in 0..2 {
                let ka: f64 = (0..4).map(|i| k[r][i] * a[i][c]).sum();
                assert!(ka.abs() < 1e-14, "K A = {ka}");
            }
            for c2 in 0..2 {
                let g: f64 = (0..4).map(|i| a[i][c] * a[i][c2]).sum();
                let want = if c == c2 { 1.0 } else { 0.0 };
                assert!((g - want).abs() < 1e-14);
            }
        }
        // Singular values agree with faer's SVD of the same matrix.
        let cm = [
            k[0][0], k[1][0], k[0][1], k[1][1], k[0][2], k[1][2], k[0][3], k[1][3],
        ];
        let (mut u, mut s, mut v) = ([0.0; 4], [0.0; 2], [0.0; 16]);
        let mut vv = [0.0; 16];
        ws.svd(&cm, 2, 4, &mut u, &mut s, &mut vv[..16]).unwrap();
        v.copy_from_slice(&vv[..16]);
        for i in 0..2 {
            assert!((s[i] - sig[i]).abs() < 1e-13 * s[0].max(1.0));
        }
    }
}

#[test]
fn sym_eig_reconstructs() {
    for &(a, b, d) in &[
        (1.0, 0.0, 1.0),
        (2.0, -3.0, 0.5),
        (-1.0, 1e-9, 4.0),
        (0.0, 1.0, 0.0),
    ] {
        let (l1, l2, w1, w2) = sym_eig_2x2(a, b, d);
        assert!(l1 >= l2);
        for (l, w) in [(l1, w1), (l2, w2)] {
            let r0 = a * w[0] + b * w[1] - l * w[0];
            let r1 = b * w[0] + d * w[1] - l * w[1];
            assert!(r0.abs() < 1e-14 && r1.abs() < 1e-14, "{a} {b} {d}");
        }
    }
}

#[test]
fn hessenberg_qr_agrees_with_faer_on_random_companions() {
    let mut ws = Workspace::new();
    let mut rnd = uniform(11);
    let mut worst = 0.0f64;
    for trial in 0..20_000 {
        let n = 1 + trial % MAX_EIG_DIM;
        // Coefficients spread over up to twelve decades, as unbalanced as eq (57)'s.
        let c: Vec<f64> = (0..n).map(|_| rnd() * 10f64.powf(6.0 * rnd())).collect();
        let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
        let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
        for i in 1..n {
            h[i][i - 1] = 1.0;
        }
        for i in 0..n {
            h[i][n - 1] = -c[i];
        }
        hessenberg_eigenvalues(&mut h, n, &mut re[..n], &mut im[..n])
            .unwrap_or_else(|e| panic!("trial {trial}: {e} c={c:?}"));
        let mut cm = [0.0; 64];
        for i in 1..n {
            cm[i + (i - 1) * n] = 1.0;
        }
        for i in 0..n {
            cm[i + (n - 1) * n] = -c[i];
        }
        let (mut fr, mut fi) = ([0.0; 8], [0.0; 8]);
        ws.eigenvalues(&cm[..n * n], n, &mut fr[..n], &mut fi[..n])
            .unwrap();
        // Same multiset as faer's, to the roots' conditioning: match greedily.
        let mut used = [false; 8];
        for k in 0..n {
            let (j, d) = (0..n)
                .filter(|&j| !used[j])
                .map(|j| (j, (re[j] - fr[k]).hypot(im[j] - fi[k])))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            used[j] = true;
            // Both are backward stable for the matrix, so they agree to about ε‖A‖ times
            // the root's condition number, which for clustered roots of a companion
            // matrix can reach 10⁸ (a small root beside large ones is only known to ε‖A‖
            // absolutely; Newton on the trim equations then polishes it).
            let norm_a = 1.0 + c.iter().map(|x| x.abs()).sum::<f64>();
            let cond = 1.0 + fr[k].hypot(fi[k]);
            worst = worst.max(d / (norm_a * cond));
            assert!(
                d < 1e-8 * norm_a * cond,
                "trial {trial}: eigenvalue {k} differs from faer's by {d:e} (c = {c:?})"
            );
        }
    }
    eprintln!("worst |λ − λ_faer| / (‖A‖ (1 + |λ|)): {worst:e}");
    assert!(worst > 0.0, "the check compared nothing");
}

/// Scaling a matrix by a power of two scales its eigenvalues exactly; the QR must not lose them
/// to underflow or overflow in between (its sweeps' first columns and its 2×2 blocks are formed
/// from products of two entries, so its range is about ‖H‖ ∈ (1e-154, 1e154), EISPACK's):
/// random Hessenberg matrices at 2^±480 (about 1e±144) against the unscaled ones.
#[test]
fn hessenberg_qr_is_scale_safe() {
    let mut rnd = uniform(5);
    for trial in 0..500 {
        let n = 3 + trial % (MAX_EIG_DIM - 2);
        let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
        for (i, row) in h.iter_mut().enumerate().take(n) {
            for x in row.iter_mut().take(n).skip(i.saturating_sub(1)) {
                *x = rnd();
            }
        }
        let eig = |scale: f64| {
            let mut g = h.map(|row| row.map(|x| x * scale));
            let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
            hessenberg_eigenvalues(&mut g, n, &mut re[..n], &mut im[..n])
                .unwrap_or_else(|e| panic!("trial {trial}, scale {scale:e}: {e}"));
            let mut v: Vec<(f64, f64)> = (0..n).map(|k| (re[k] / scale, im[k] / scale)).collect();
            v.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
            v
        };
        let base = eig(1.0);
        let norm = base.iter().map(|e| e.0.hypot(e.1)).fold(1.0, f64::max);
        for scale in [2f64.powi(-480), 2f64.powi(480)] {
            for (x, y) in base.iter().zip(eig(scale)) {
                let d = (x.0 - y.0).hypot(x.1 - y.1);
                assert!(
                    d < 1e-9 * norm,
                    "trial {trial}, scale {scale:e}: {x:?} vs {y:?} (scaled back)"
                );
            }
        }
    }
}

/// Two QRs run together give each matrix the bits it gets alone, whatever the sizes, scales
/// and sweep counts of the two (random Hessenberg matrices of 3 to 8 rows, some nearly split),
/// and one that fails leaves the other's result alone.
#[test]
fn paired_qr_is_the_single_one_bit_for_bit() {
    let mut rnd = uniform(17);
    let mut random = |n: usize| {
        let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
        let scale = 10f64.powf(3.0 * rnd());
        for (i, row) in h.iter_mut().enumerate().take(n) {
            for (j, x) in row.iter_mut().enumerate().take(n) {
                if i <= j + 1 {
                    *x = rnd() * if (i + j) % 3 == 0 { scale } else { 1.0 };
                }
            }
        }
        if rnd() > 0.7 {
            h[n / 2][n / 2 - 1] *= 1e-17;
        }
        h
    };
    let alone = |h: &[[f64; MAX_EIG_DIM]; MAX_EIG_DIM], n: usize| {
        let (mut g, mut re, mut im) = (*h, [0.0; MAX_EIG_DIM], [0.0; MAX_EIG_DIM]);
        let ok = hqr::francis_qr(&mut g, n, &mut re, &mut im).is_ok();
        (ok, re.map(f64::to_bits), im.map(f64::to_bits))
    };
    let mut distinct = 0;
    for trial in 0..3000 {
        let n = 3 + trial % 6;
        let (mut a, mut b) = (random(n), random(n));
        if trial % 100 == 0 {
            b[1][0] = f64::NAN;
        }
        let (want_a, want_b) = (alone(&a, n), alone(&b, n));
        let (mut ra, mut ia, mut rb, mut ib) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
        let [got_a, got_b] = hqr::francis_qr_pair(
            [&mut a, &mut b],
            n,
            [(&mut ra[..], &mut ia[..]), (&mut rb[..], &mut ib[..])],
        );
        assert_eq!(want_b.0, got_b.is_ok(), "trial {trial}");
        assert!(want_a.0 && got_a.is_ok(), "trial {trial}");
        assert_eq!(
            (ra.map(f64::to_bits), ia.map(f64::to_bits)),
            (want_a.1, want_a.2)
        );
        if got_b.is_ok() {
            assert_eq!(
                (rb.map(f64::to_bits), ib.map(f64::to_bits)),
                (want_b.1, want_b.2)
            );
        }
        distinct += (want_a.1 != want_b.1) as usize;
    }
    assert!(distinct > 2900, "{distinct}");
}

#[test]
fn hessenberg_qr_known_roots() {
    // Roots 1..8, a complex pair with a multiple real root, and a zero root.
    let cases: [&[(f64, f64)]; 3] = [
        &[
            (1.0, 0.0),
            (2.0, 0.0),
            (3.0, 0.0),
            (4.0, 0.0),
            (5.0, 0.0),
            (6.0, 0.0),
            (7.0, 0.0),
            (8.0, 0.0),
        ],
        &[
            (0.5, 2.0),
            (0.5, -2.0),
            (-1.0, 0.0),
            (-1.0, 0.0),
            (3.0, 0.0),
        ],
        &[
            (0.0, 0.0),
            (1e-3, 0.0),
            (1e3, 0.0),
            (-2.0, 1e-3),
            (-2.0, -1e-3),
        ],
    ];
    for roots in cases {
        // Expand Π (t − r) with real coefficients (pairs are conjugate).
        let mut poly = vec![(1.0f64, 0.0f64)];
        for &(a, b) in roots {
            let mut next = vec![(0.0, 0.0); poly.len() + 1];
            for (k, &(pr, pi)) in poly.iter().enumerate() {
                next[k + 1].0 += pr;
                next[k + 1].1 += pi;
                next[k].0 -= pr * a - pi * b;
                next[k].1 -= pr * b + pi * a;
            }
            poly = next;
        }
        let n = roots.len();
        let c: Vec<f64> = poly[..n].iter().map(|z| z.0).collect();
        let mut ws = Workspace::new();
        let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
        let method = ws
            .companion_eigenvalues(&c, &mut re[..n], &mut im[..n])
            .unwrap();
        assert_eq!(method, EigenMethod::HessenbergQr);
        for &(a, b) in roots {
            let d = (0..n)
                .map(|k| (re[k] - a).hypot(im[k] - b))
                .fold(f64::INFINITY, f64::min);
            // A double root is only determined to about sqrt(ε).
            assert!(
                d < 1e-6 * (1.0 + a.hypot(b)),
                "root {a}+{b}i missed by {d:e}"
            );
        }
    }
}

#[test]
fn hessenberg_qr_rejects_non_finite_input() {
    let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
    h[0][1] = f64::NAN;
    h[1][0] = 1.0;
    let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
    assert!(hessenberg_eigenvalues(&mut h, 2, &mut re, &mut im).is_err());
}

#[test]
fn eigenvalues_of_companion() {
    // (w-1)(w-2)(w-3) = w³ - 6w² + 11w - 6.
    let mut ws = Workspace::new();
    let c = [0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 6.0, -11.0, 6.0];
    let (mut re, mut im) = ([0.0; 3], [0.0; 3]);
    ws.eigenvalues(&c, 3, &mut re, &mut im).unwrap();
    let mut r = re.to_vec();
    r.sort_by(f64::total_cmp);
    for (got, want) in r.iter().zip([1.0, 2.0, 3.0]) {
        assert!((got - want).abs() < 1e-12);
    }
    assert!(im.iter().all(|x| x.abs() < 1e-12));
}
