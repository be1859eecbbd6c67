//! Continuous-time algebraic Riccati equation (CARE), LQR and Kalman–Bucy gains.
//!
//! Hand-written because no well-kept Rust crate solves the CARE. The stabilizing
//! solution comes from the matrix sign function of the Hamiltonian (Roberts 1971,
//! published in Int. J. Control 32, 1980), read off by least squares as in Gardiner &
//! Laub (Int. J. Control 44, 1986). The sign is computed by the Newton iteration with
//! determinant scaling (Byers, Linear Algebra Appl. 85, 1987). The result is then
//! polished by Newton–Kleinman steps (Kleinman, IEEE Trans. Autom. Control 13, 1968).
//! Each step solves a Lyapunov equation by Kronecker vectorisation, which is fine for
//! the sizes supported here (n ≤ 8, so at most a 64 × 64 solve).
//!
//! Bad input gives a typed [`RiccatiError`], never a panic.

use nalgebra::{DMatrix, DVector, Schur, SymmetricEigen, SVD};
use thiserror::Error;

type Mat = DMatrix<f64>;

/// Largest supported state dimension.
const MAX_N: usize = 8;
/// Largest accepted final relative residual.
const RESIDUAL_TOL: f64 = 1e-9;
/// Relative asymmetry tolerated in matrices that must be symmetric.
const SYM_TOL: f64 = 1e-10;
/// Iteration cap of the sign iteration.
const SIGN_MAX_ITER: usize = 100;
/// Relative step at which the sign iteration has converged.
const SIGN_TOL: f64 = 1e-13;
/// Number of Newton–Kleinman polishing steps.
const POLISH_STEPS: usize = 3;
/// Iteration cap of the Schur, SVD and symmetric eigen decompositions.
const EIG_MAX_ITER: usize = 10_000;

/// Errors of the Riccati solvers.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RiccatiError {
    /// The shapes are inconsistent: `what` names the matrix.
    #[error("{what} has shape {found:?}, expected {expected:?}")]
    Dimension {
        /// Name of the offending matrix.
        what: &'static str,
        /// Shape it should have.
        expected: (usize, usize),
        /// Shape it has.
        found: (usize, usize),
    },
    /// The state dimension is outside `1..=8`.
    #[error("state dimension {n} is outside the supported range 1..=8")]
    Size {
        /// The state dimension given.
        n: usize,
    },
    /// R (or V) is not symmetric positive definite, or Q (or W) is not symmetric
    /// positive semidefinite.
    #[error("{what} is not symmetric positive definite (semidefinite for Q and W)")]
    NotPositiveDefinite {
        /// Name of the offending matrix.
        what: &'static str,
    },
    /// No usable stabilizing solution: the Hamiltonian has eigenvalues on or near the
    /// imaginary axis, the sign iteration did not converge, a linear solve was singular
    /// (not stabilizable/detectable), or an input has a non-finite entry.
    #[error("no stabilizing solution: {reason}")]
    NoStabilizingSolution {
        /// What went wrong.
        reason: String,
    },
    /// The final relative residual is above 1e-9.
    #[error("relative Riccati residual {residual:e} is above 1e-9")]
    Inaccurate {
        /// The relative residual reached, as in [`care_residual`].
        residual: f64,
    },
}

fn no_solution(reason: impl Into<String>) -> RiccatiError {
    let reason = reason.into();
    RiccatiError::NoStabilizingSolution { reason }
}

/// Names of the B, Q and R roles in error messages.
const CARE_NAMES: [&str; 3] = ["B", "Q", "R"];
const KALMAN_NAMES: [&str; 3] = ["C", "W", "V"];

/// Checks the shape, then that all entries are finite.
fn check(what: &'static str, m: &Mat, expected: (usize, usize)) -> Result<(), RiccatiError> {
    let found = m.shape();
    if found != expected {
        return Err(RiccatiError::Dimension {
            what,
            expected,
            found,
        });
    }
    if !m.iter().all(|x| x.is_finite()) {
        return Err(no_solution(format!("{what} has a non-finite entry")));
    }
    Ok(())
}

/// Checks that A is square, finite and of supported size, and returns n.
fn check_a(a: &Mat) -> Result<usize, RiccatiError> {
    let n = a.nrows();
    if a.ncols() == n && !(1..=MAX_N).contains(&n) {
        return Err(RiccatiError::Size { n });
    }
    check("A", a, (n, n)).map(|()| n)
}

fn symmetric_part(m: &Mat) -> Mat {
    (m + m.transpose()) * 0.5
}

/// The symmetric part of `m`, or `NotPositiveDefinite` if `m` is not symmetric.
fn symmetrised(what: &'static str, m: &Mat) -> Result<Mat, RiccatiError> {
    if (m - m.transpose()).norm() <= SYM_TOL * m.norm() {
        Ok(symmetric_part(m))
    } else {
        Err(RiccatiError::NotPositiveDefinite { what })
    }
}

/// Largest real part of the eigenvalues, or `None` if the Schur form did not converge.
fn max_real_part(m: &Mat) -> Option<f64> {
    let schur = Schur::try_new(m.clone(), f64::EPSILON, EIG_MAX_ITER)?;
    let eigs = schur.complex_eigenvalues();
    Some(eigs.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max))
}

/// A validated CARE  AᵀP + PA − P G P + Q = 0  with G = B R⁻¹ Bᵀ.
struct Care {
    a: Mat,
    b: Mat,
    q: Mat,
    r: Mat,
    /// R⁻¹ Bᵀ (m × n).
    rinv_bt: Mat,
    /// B R⁻¹ Bᵀ (n × n).
    g: Mat,
}

impl Care {
    fn new(
        a: &Mat,
        b: &Mat,
        q: &Mat,
        r: &Mat,
        names: [&'static str; 3],
    ) -> Result<Self, RiccatiError> {
        let [b_name, q_name, r_name] = names;
        let n = check_a(a)?;
        let m = b.ncols().max(1);
        check(b_name, b, (n, m))?;
        check(q_name, q, (n, n))?;
        let not_pd = |what| RiccatiError::NotPositiveDefinite { what };
        match check(r_name, r, (m, m)) {
            Err(RiccatiError::NoStabilizingSolution { .. }) => return Err(not_pd(r_name)),
            other => other?,
        }
        let (q, r) = (symmetrised(q_name, q)?, symmetrised(r_name, r)?);
        let chol = r.clone().cholesky().ok_or(not_pd(r_name))?;
        let eig = SymmetricEigen::try_new(q.clone(), f64::EPSILON, EIG_MAX_ITER);
        if eig.is_none_or(|e| e.eigenvalues.min() < -SYM_TOL * q.norm()) {
            return Err(not_pd(q_name));
        }
        let rinv_bt = chol.solve(&b.transpose());
        let g = symmetric_part(&(b * &rinv_bt));
        let (a, b) = (a.clone(), b.clone());
        Ok(Self {
            a,
            b,
            q,
            r,
            rinv_bt,
            g,
        })
    }

    fn residual(&self, p: &Mat) -> f64 {
        relative_residual(&self.a, &self.g, &self.q, p)
    }

    /// Stabilizing solution: sign function, least squares, Newton–Kleinman polish.
    fn solve(&self) -> Result<Mat, RiccatiError> {
        let n = self.a.nrows();
        // With Q = 0 and A Hurwitz the stabilizing solution is exactly zero, and the
        // relative residual could not certify a rounding-level P there.
        let q_zero = self.q.iter().all(|&x| x == 0.0);
        if q_zero && max_real_part(&self.a).is_some_and(|re| re < 0.0) {
            return Ok(Mat::zeros(n, n));
        }
        // H = [[A, −G], [−Q, −Aᵀ]]
        let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => self.a[(i, j)],
            (true, false) => -self.g[(i, j - n)],
            (false, true) => -self.q[(i - n, j)],
            (false, false) => -self.a[(j - n, i - n)],
        });
        let (p, residual) = self.polish(graph_solution(&matrix_sign(&h)?, n)?);
        if residual.is_nan() || residual > RESIDUAL_TOL {
            return Err(RiccatiError::Inaccurate { residual });
        }
        match max_real_part(&(&self.a - &self.g * &p)) {
            Some(re) if re < 0.0 => Ok(p),
            Some(re) => Err(no_solution(format!(
                "closed-loop eigenvalue with real part {re:e}"
            ))),
            None => Err(no_solution("closed-loop eigenvalues did not converge")),
        }
    }

    /// Up to [`POLISH_STEPS`] Newton–Kleinman steps, each kept only if it lowers the
    /// residual. Returns the best P and its residual.
    fn polish(&self, p0: Mat) -> (Mat, f64) {
        let (mut best_res, mut best) = (self.residual(&p0), p0);
        for _ in 0..POLISH_STEPS {
            let k = &self.rinv_bt * &best;
            let ak = &self.a - &self.b * &k;
            let rhs = &self.q + k.transpose() * &self.r * &k;
            let Some(x) = solve_lyapunov(&ak, &rhs) else {
                break;
            };
            let res = self.residual(&x);
            if res.is_nan() || res >= best_res {
                break;
            }
            (best_res, best) = (res, x);
        }
        (best, best_res)
    }
}

/// Matrix sign function by the determinant-scaled Newton iteration.
fn matrix_sign(h: &Mat) -> Result<Mat, RiccatiError> {
    let singular = || no_solution("singular sign iterate (eigenvalues on the imaginary axis)");
    let dim = h.nrows() as f64;
    let (mut z, mut scale, mut prev_delta) = (h.clone(), true, f64::INFINITY);
    for _ in 0..SIGN_MAX_ITER {
        let lu = z.clone().lu();
        let z_inv = lu.try_inverse().ok_or_else(singular)?;
        let c = if scale {
            let log_det: f64 = lu.u().diagonal().iter().map(|u| u.abs().ln()).sum();
            (-log_det / dim).exp()
        } else {
            1.0
        };
        let next = (&z * c + z_inv / c) * 0.5;
        if !next.iter().all(|x| x.is_finite()) {
            return Err(singular());
        }
        let delta = (&next - &z).norm() / next.norm();
        z = next;
        // Stop on a tiny step, or when unscaled quadratic convergence stalls at rounding level.
        if delta <= SIGN_TOL || (!scale && delta < 1e-8 && delta > 0.5 * prev_delta) {
            return Ok(z);
        }
        scale &= delta >= 1e-3;
        prev_delta = delta;
    }
    Err(no_solution(
        "sign iteration did not converge (eigenvalues near the imaginary axis)",
    ))
}

/// Solves [W12; W22 + I] P = −[W11 + I; W21] by SVD least squares and symmetrises.
fn graph_solution(w: &Mat, n: usize) -> Result<Mat, RiccatiError> {
    // W + I = [[W11 + I, W12], [W21, W22 + I]]: its right block column is the matrix,
    // its left one the negated right-hand side.
    let w_plus_i = w + Mat::identity(2 * n, 2 * n);
    let lhs = w_plus_i.columns(n, n).into_owned();
    let rhs = -w_plus_i.columns(0, n);
    let svd = SVD::try_new(lhs, true, true, f64::EPSILON, EIG_MAX_ITER)
        .ok_or_else(|| no_solution("SVD of the stable subspace did not converge"))?;
    let s_max = svd.singular_values.max();
    if svd.singular_values.min() <= 1e-10 * s_max {
        return Err(no_solution(
            "stable invariant subspace is not a graph [I; P] (not stabilizable/detectable)",
        ));
    }
    let p = svd.solve(&rhs, f64::EPSILON * s_max).map_err(no_solution)?;
    Ok(symmetric_part(&p))
}

/// Solves Akᵀ X + X Ak + rhs = 0 by Kronecker vectorisation and LU.
fn solve_lyapunov(ak: &Mat, rhs: &Mat) -> Option<Mat> {
    let n = ak.nrows();
    let (id, akt) = (Mat::identity(n, n), ak.transpose());
    let op = id.kronecker(&akt) + akt.kronecker(&id);
    let v = op
        .lu()
        .solve(&DVector::from_column_slice((-rhs).as_slice()))?;
    let x = Mat::from_column_slice(n, n, v.as_slice());
    x.iter().all(|e| e.is_finite()).then(|| symmetric_part(&x))
}

fn relative_residual(a: &Mat, g: &Mat, q: &Mat, p: &Mat) -> f64 {
    let pgp = p * g * p;
    let res = a.transpose() * p + p * a - &pgp + q;
    let scale = q.norm() + 2.0 * a.norm() * p.norm() + pgp.norm();
    res.norm() / scale.max(f64::MIN_POSITIVE)
}

/// Stabilizing solution P (symmetric, PSD) of the continuous-time algebraic Riccati
/// equation `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0`, for n = A.nrows() in 1..=8, B n×m,
/// Q n×n symmetric PSD, R m×m symmetric positive definite.
///
/// "Stabilizing" means that A − B R⁻¹ Bᵀ P is Hurwitz; this is checked before returning.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    Care::new(a, b, q, r, CARE_NAMES)?.solve()
}

/// Relative residual ‖AᵀP + PA − PBR⁻¹BᵀP + Q‖_F / max(‖Q‖_F + 2‖A‖_F‖P‖_F +
/// ‖P B R⁻¹ Bᵀ P‖_F, tiny), with tiny = `f64::MIN_POSITIVE`.
///
/// Returns `f64::INFINITY` if the shapes are inconsistent or R is singular.
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let (n, m) = b.shape();
    let shapes = [a.shape(), q.shape(), r.shape(), p.shape()];
    if shapes != [(n, n), (n, n), (m, m), (n, n)] {
        return f64::INFINITY;
    }
    if m == 0 {
        return relative_residual(a, &Mat::zeros(n, n), q, p);
    }
    match r.clone().lu().solve(&b.transpose()) {
        Some(rinv_bt) => relative_residual(a, &(b * rinv_bt), q, p),
        None => f64::INFINITY,
    }
}

/// LQR gain K = R⁻¹ Bᵀ P (m×n) for u = −K x, with P from [`solve_care`].
pub fn lqr_gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let care = Care::new(a, b, q, r, CARE_NAMES)?;
    Ok(&care.rinv_bt * care.solve()?)
}

/// Steady-state Kalman–Bucy gain L = Σ Cᵀ V⁻¹ (n×p) where Σ solves the filter Riccati
/// equation `A Σ + Σ Aᵀ − Σ Cᵀ V⁻¹ C Σ + W = 0` (W = process-noise covariance, n×n,
/// V = measurement-noise covariance, p×p), obtained by duality as
/// `solve_care(Aᵀ, Cᵀ, W, V)`. A − L C is then Hurwitz.
pub fn kalman_gain(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    w: &DMatrix<f64>,
    v: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = check_a(a)?;
    check("C", c, (c.nrows().max(1), n))?;
    let care = Care::new(&a.transpose(), &c.transpose(), w, v, KALMAN_NAMES)?;
    // rinv_bt = V⁻¹ C, so (V⁻¹ C Σ)ᵀ = Σ Cᵀ V⁻¹.
    Ok((&care.rinv_bt * care.solve()?).transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::dmatrix;

    fn s(x: f64) -> Mat {
        dmatrix![x]
    }

    fn double_integrator() -> (Mat, Mat) {
        (dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0])
    }

    fn assert_hurwitz(m: &Mat) {
        let worst = m
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(f64::MIN, f64::max);
        assert!(worst < 0.0, "not Hurwitz: max real part {worst}");
    }

    /// Deterministic 64-bit LCG giving matrices with entries in [-scale, scale).
    struct Lcg(u64);

    impl Lcg {
        fn matrix(&mut self, rows: usize, cols: usize, scale: f64) -> Mat {
            Mat::from_fn(rows, cols, |_, _| {
                self.0 = self
                    .0
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                scale * ((self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
            })
        }
    }

    #[test]
    fn double_integrator_matches_closed_form() {
        let (a, b) = double_integrator();
        let q = Mat::identity(2, 2);
        for r in [0.1f64, 1.0, 1.7, 4.5, 100.0] {
            let sr = r.sqrt();
            let k = lqr_gain(&a, &b, &q, &s(r)).unwrap();
            let k_exact = dmatrix![1.0 / sr, ((2.0 * sr + 1.0) / r).sqrt()];
            assert_relative_eq!(k, k_exact, max_relative = 1e-10);
            let p = solve_care(&a, &b, &q, &s(r)).unwrap();
            let (p12, p22) = (sr, (r * (2.0 * sr + 1.0)).sqrt());
            let p_exact = dmatrix![p12 * p22 / r, p12; p12, p22];
            assert_relative_eq!(p, p_exact, max_relative = 1e-10);
            let res = care_residual(&a, &b, &q, &s(r), &p);
            println!("double integrator r = {r}: residual {res:.1e}");
            assert!(res < 1e-12);
            // The residual measure notices a relative error of 1e-6 in one entry.
            let mut wrong = p.clone();
            wrong[(0, 0)] *= 1.0 + 1e-6;
            assert!(care_residual(&a, &b, &q, &s(r), &wrong) > 1e-8);
        }
        assert_eq!(care_residual(&a, &b, &q, &s(1.0), &s(1.0)), f64::INFINITY);
    }

    #[test]
    fn newton_kleinman_polish_recovers_from_a_perturbed_start() {
        let (a, b) = double_integrator();
        let care = Care::new(&a, &b, &Mat::identity(2, 2), &s(1.0), CARE_NAMES).unwrap();
        let exact = dmatrix![3f64.sqrt(), 1.0; 1.0, 3f64.sqrt()];
        let start = &exact * (1.0 + 1e-5);
        let (p, res) = care.polish(start.clone());
        println!(
            "polish: residual {:.1e} -> {res:.1e}",
            care.residual(&start)
        );
        assert!(res < 1e-14);
        assert_relative_eq!(p, exact, max_relative = 1e-12);
    }

    #[test]
    fn random_systems_have_small_residual_and_stable_closed_loop() {
        let mut rng = Lcg(0x5eed_1234_abcd_0001);
        let mut worst: f64 = 0.0;
        for n in 1..=MAX_N {
            for m in 1..=3 {
                for variant in 0..3 {
                    let (a, b) = (rng.matrix(n, n, 2.0), rng.matrix(n, m, 1.0));
                    let f = rng.matrix([0, n, 1][variant], n, 1.0);
                    // Q = I, full-rank FᵀF, or rank-one FᵀF (detectable for generic A).
                    let q = if variant == 0 {
                        Mat::identity(n, n)
                    } else {
                        f.tr_mul(&f)
                    };
                    let f = rng.matrix(m, m, 1.0);
                    let r = f.tr_mul(&f) + Mat::identity(m, m) * 0.1;
                    let case = format!("n={n} m={m} variant={variant}");
                    let p = solve_care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{case}: {e}"));
                    let res = care_residual(&a, &b, &q, &r, &p);
                    assert!(res < 1e-9, "{case}: residual {res:e}");
                    worst = worst.max(res);
                    assert_eq!(p, p.transpose());
                    let min_eig = p.clone().symmetric_eigen().eigenvalues.min();
                    assert!(min_eig > -1e-9 * p.norm(), "{case}: P not PSD: {min_eig}");
                    assert_hurwitz(&(&a - &b * lqr_gain(&a, &b, &q, &r).unwrap()));
                }
            }
        }
        println!("72 random systems: worst relative residual {worst:.1e}");
    }

    #[test]
    fn scalar_case_matches_formula() {
        // 2aP − b²P²/r + q = 0 has the stabilizing root P = (ar + √(a²r² + b²qr)) / b².
        let cases: [(f64, f64, f64, f64); 3] = [
            (1.0, 1.0, 1.0, 1.0),
            (-2.0, 0.5, 3.0, 0.2),
            (3.0, 2.0, 0.0, 1.5),
        ];
        let more = [
            (-1.0, 1.0, 0.0, 1.0),
            (0.0, 4.0, 10.0, 0.01),
            (50.0, 0.1, 1e-3, 7.0),
        ];
        for (a, b, q, r) in cases.into_iter().chain(more) {
            let expected = (a * r + (a * a * r * r + b * b * q * r).sqrt()) / (b * b);
            let p = solve_care(&s(a), &s(b), &s(q), &s(r)).unwrap()[(0, 0)];
            assert_relative_eq!(p, expected, max_relative = 1e-12);
            assert!(a - b * b * p / r < 0.0);
        }
    }

    /// Checks the filter Riccati residual and A − LC Hurwitz; returns L.
    fn check_filter(a: &Mat, c: &Mat, w: &Mat, v: &Mat) -> Mat {
        let l = kalman_gain(a, c, w, v).unwrap();
        let sigma = solve_care(&a.transpose(), &c.transpose(), w, v).unwrap();
        let v_inv = v.clone().try_inverse().unwrap();
        let scsc = &sigma * c.transpose() * &v_inv * c * &sigma;
        let res = a * &sigma + &sigma * a.transpose() - &scsc + w;
        let rel = res.norm() / (w.norm() + 2.0 * a.norm() * sigma.norm() + scsc.norm());
        println!("filter Riccati residual {rel:.1e}");
        assert!(rel < 1e-9);
        assert_relative_eq!(l, &sigma * c.transpose() * v_inv, max_relative = 1e-12);
        assert_hurwitz(&(a - &l * c));
        l
    }

    #[test]
    fn kalman_gain_by_duality() {
        let (a, b) = double_integrator();
        let w = &b * 15.0 * b.transpose();
        for v in [1.0, 0.25] {
            let l = check_filter(&a, &dmatrix![1.0, 0.0], &w, &s(v));
            // Position measurement of a double integrator: L = [√2 (w/v)^¼, √(w/v)].
            let ratio: f64 = 15.0 / v;
            let l_exact = dmatrix![2f64.sqrt() * ratio.powf(0.25); ratio.sqrt()];
            assert_relative_eq!(l, l_exact, max_relative = 1e-10);
        }
        let id = Mat::identity(2, 2);
        assert_eq!(check_filter(&a, &id, &w, &id).shape(), (2, 2));
    }

    #[test]
    fn invalid_inputs_give_typed_errors() {
        use RiccatiError::*;
        let (a, b) = double_integrator();
        let (q, r, id9) = (Mat::identity(2, 2), s(1.0), Mat::identity(9, 9));
        let (col9, empty) = (Mat::from_element(9, 1, 1.0), Mat::zeros(0, 0));
        let not_pd = |what| NotPositiveDefinite { what };
        let dim = |what, expected, found| Dimension {
            what,
            expected,
            found,
        };
        let reason = "A has a non-finite entry".to_string();
        let (c, c3, b3) = (
            dmatrix![1.0, 0.0],
            dmatrix![1.0, 0.0, 0.0],
            dmatrix![0.0; 1.0; 0.0],
        );
        let (asym, a23, a_inf) = (
            dmatrix![1.0, 1.0; 0.0, 1.0],
            Mat::zeros(2, 3),
            &a * f64::INFINITY,
        );
        let cases = [
            (solve_care(&id9, &col9, &id9, &r), Size { n: 9 }),
            (solve_care(&empty, &empty, &empty, &empty), Size { n: 0 }),
            (solve_care(&a, &b, &q, &s(0.0)), not_pd("R")),
            (solve_care(&a, &b, &q, &s(-1.0)), not_pd("R")),
            (solve_care(&a, &b, &q, &s(f64::NAN)), not_pd("R")),
            (solve_care(&a, &q, &q, &asym), not_pd("R")),
            (solve_care(&a, &b, &-&q, &r), not_pd("Q")),
            (solve_care(&a, &b, &asym, &r), not_pd("Q")),
            (solve_care(&a, &b3, &q, &r), dim("B", (2, 1), (3, 1))),
            (solve_care(&a23, &b, &q, &r), dim("A", (2, 2), (2, 3))),
            (solve_care(&a, &b, &q, &q), dim("R", (1, 1), (2, 2))),
            (lqr_gain(&a, &b, &r, &r), dim("Q", (2, 2), (1, 1))),
            (
                lqr_gain(&a_inf, &b, &q, &r),
                NoStabilizingSolution { reason },
            ),
            // Kalman errors name the filter matrices.
            (kalman_gain(&a, &c3, &q, &r), dim("C", (1, 2), (1, 3))),
            (kalman_gain(&a, &c, &r, &r), dim("W", (2, 2), (1, 1))),
            (kalman_gain(&a, &c, &q, &s(0.0)), not_pd("V")),
        ];
        for (got, want) in cases {
            assert_eq!(got, Err(want));
        }
    }

    #[test]
    fn unstabilizable_or_undetectable_systems_are_rejected() {
        let (a, b) = double_integrator();
        let (q, r) = (Mat::identity(2, 2), s(1.0));
        let errs = [
            // The unstable second state cannot be reached from u.
            solve_care(&Mat::identity(2, 2), &dmatrix![1.0; 0.0], &q, &r),
            // Q = 0: the Hamiltonian has eigenvalues at the origin.
            solve_care(&a, &b, &Mat::zeros(2, 2), &r),
            // Velocity measured only: the drifting position is not detectable.
            kalman_gain(&a, &dmatrix![0.0, 1.0], &q, &r),
        ];
        for err in errs {
            println!("{err:?}");
            let ok = matches!(
                err,
                Err(RiccatiError::NoStabilizingSolution { .. } | RiccatiError::Inaccurate { .. })
            );
            assert!(ok, "{err:?}");
        }
    }
}
