//! The eigen step's tests: triples against faer, and the two ways to the vectors against
//! each other.

use super::*;

/// Checks one matrix: A r = λ r, l A = λ l, l·r = 1, and the eigenvalues the same multiset
/// as faer's general eigen-decomposition (an independent reduction and QR) gives for `b`,
/// a matrix similar to `a` with entries of order one, to `tol`.
fn check(
    a: &[[f64; N]; N],
    b: &[[f64; N]; N],
    tol: f64,
    first: usize,
    ws: &mut crate::linalg::Workspace,
) -> usize {
    let out = eigen_triples(a, first).unwrap();
    let norm = a.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    for t in &out {
        let rn = t.right.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let ln = t.left.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for i in 0..N {
            let ar: C = (0..N).map(|j| t.right[j] * a[i][j]).sum();
            let la: C = (0..N).map(|j| t.left[j] * a[j][i]).sum();
            // The LU's null vectors (18 860 eigenvalues here) or one step of inverse
            // iteration from a flat start (2 986, where H nearly splits): relative
            // residuals up to 8.4e-11 (right) and 8.6e-9 (left) of ‖A‖‖x‖ over these 4 000
            // matrices and eight starts (from β, production's: 1.2e-12 and 2.6e-9), the
            // worst where two eigenvalues lie close; far below what participation factors
            // need.
            let (rr, lr) = (
                (ar - t.value * t.right[i]).norm(),
                (la - t.value * t.left[i]).norm(),
            );
            assert!(
                rr < 1e-8 * norm * rn,
                "right residual {rr} (‖A‖ {norm}, λ {})",
                t.value
            );
            assert!(
                lr < 1e-8 * norm * ln,
                "left residual {lr} (‖A‖ {norm}, λ {})",
                t.value
            );
        }
        let d: C = (0..N).map(|i| t.left[i] * t.right[i]).sum();
        assert!((d - C::new(1.0, 0.0)).norm() < 1e-12);
    }
    let cm: Vec<f64> = (0..N * N).map(|k| b[k % N][k / N]).collect();
    let (mut fr, mut fi) = ([0.0; N], [0.0; N]);
    ws.eigenvalues(&cm, N, &mut fr, &mut fi).unwrap();
    let mut used = [false; N];
    for t in &out {
        let (j, d) = (0..N)
            .filter(|&j| !used[j])
            .map(|j| (j, (t.value - C::new(fr[j], fi[j])).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        used[j] = true;
        assert!(
            d < tol,
            "{} vs faer {}+{}i (‖A‖ {norm})",
            t.value,
            fr[j],
            fi[j]
        );
    }
    out.iter().filter(|t| t.value.im != 0.0).count()
}

/// Random non-symmetric matrices, with their states scaled over six decades (as the
/// stability Jacobian mixes m/s, rad and rad/s), and block-diagonal ones (symmetric
/// flight decouples the longitudinal and lateral states exactly).
#[test]
fn triples_are_eigen_triples() {
    let mut ws = crate::linalg::Workspace::new();
    let mut s = 1u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut complex = 0;
    for trial in 0..2000 {
        let mut b = [[0.0; N]; N];
        for (i, row) in b.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                let coupled = trial % 4 != 0 || (i < 4) == (j < 4);
                *x = if coupled { rnd() } else { 0.0 };
            }
        }
        // A = D B D⁻¹: the same spectrum, rows and columns far apart in size.
        let scale: [f64; N] = std::array::from_fn(|_| 10f64.powf(3.0 * rnd()));
        let a: [[f64; N]; N] =
            std::array::from_fn(|i| std::array::from_fn(|j| b[i][j] * scale[i] / scale[j]));
        // faer on B is backward stable for B (‖B‖ ≤ 4): the two agree to 2.4e-14 at worst
        // here. On A, ‖A‖ reaches 10⁵; balanced before its reduction (powers of two, so D
        // is undone exactly) it agrees with faer on B to 1.1e-14 at worst here (3.5e-11
        // when the balancing ran on the Hessenberg form instead).
        // Every state in turn starts the reduction (production starts from β).
        complex += check(&b, &b, 1e-13, trial % N, &mut ws);
        complex += check(&a, &b, 1e-13, trial % N, &mut ws);
    }
    assert!(complex > 4000, "the test wants complex pairs ({complex})");
}

/// Hyman's recurrences (hyman.rs) and inverse iteration alone give the same participations
/// on stiff, badly scaled matrices like the stability Jacobian's: two independent ways to
/// the vectors.
#[test]
fn recurrences_and_inverse_iteration_agree() {
    // Uniform in [−½, ½).
    let mut uniform = crate::linalg::tests::uniform(3);
    let mut rnd = || 0.5 * uniform();
    let mut worst = 0.0f64;
    for trial in 0..2000 {
        let scale: [f64; N] = std::array::from_fn(|_| 10f64.powf(3.0 * rnd()));
        let stiff: [f64; N] = std::array::from_fn(|_| 10f64.powf(3.0 * rnd()));
        let a: [[f64; N]; N] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let d = if i == j { stiff[i] } else { 1.0 };
                rnd() * d * scale[i] / scale[j]
            })
        });
        let red = reduce(&a, trial % N);
        let mut h = red.hess;
        let (mut re, mut im) = ([0.0; N], [0.0; N]);
        francis_qr(&mut h, N, &mut re, &mut im).unwrap();
        let (mut fast, mut slow) = (Shares::new(), Shares::new());
        vectors_each_by(&red, &re, &im, &mut fast, true).unwrap();
        vectors_each_by(&red, &re, &im, &mut slow, false).unwrap();
        for (f, g) in fast.0.iter().zip(&slow.0) {
            assert_eq!(f.value, g.value);
            for (x, y) in f.participation.iter().zip(&g.participation) {
                worst = worst.max((x - y).abs());
            }
        }
    }
    // Participations are shares in [0, 1]; the mode names compare sums of them with 0.75
    // and with each other. Worst here 9.8e-9, where two eigenvalues lie close (either
    // way's backward error, up to 1e-8 for inverse iteration, times their condition).
    assert!(worst < 1e-7, "participations differ by {worst:e}");
}
