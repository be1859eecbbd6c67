//! Continuous-time algebraic Riccati equation (CARE), LQR and Kalman–Bucy gains.
//!
//! Hand-written because no well-kept Rust crate solves the CARE. The stabilizing
//! solution comes from the matrix sign function of the Hamiltonian (Roberts 1971,
//! published in Int. J. Control 32, 1980), read off by least squares as in Gardiner &
//! Laub (Int. J. Control 44, 1986). The sign is computed by the Newton iteration with
//! determinant scaling (Byers, Linear Algebra Appl. 85, 1987). The result is then refined
//! by Newton–Kleinman steps (Kleinman, IEEE Trans. Autom. Control 13, 1968) in correction
//! form, for as long as each step lowers the residual: the least-squares read-off loses
//! accuracy as ‖P‖ grows, and each step roughly squares the relative error until rounding
//! stops it. Each step solves a Lyapunov equation by Kronecker vectorisation, which is fine
//! for the sizes supported here (n ≤ 8, so at most a 64 × 64 solve).
//!
//! Whether a solution is found is decided by that refinement with the residual summed in
//! doubles: at an equation so ill-conditioned that no double-precision X is accurate, its
//! rounding keeps the steps from reaching the tolerance, and the equation is refused. A
//! solution found is then polished by more steps whose residual, which also judges between
//! candidate solutions, is summed in compensated arithmetic (the Dot2 dot product of Ogita,
//! Rump & Oishi, SIAM J. Sci. Comput. 26, 2005: as accurate as twice the working
//! precision). The terms of
//! AᵀX + XA − XGX + Q are much larger than the residual of an accurate X when ‖X‖ is large,
//! and summed in plain doubles their rounding alone would be a residual of about 1e-10
//! relative at ‖X‖ ≈ 1e6: it would hide errors of X below that and stop the steps there.
//! The quadratic term is formed from B and R as (XB)(R⁻¹BᵀX), not from the rounded
//! G = BR⁻¹Bᵀ, whose rounding would move X by its condition times ε. With the residual exact
//! to rounding, the correction is accurate to working precision (iterative refinement with
//! an extra-precise residual), whatever the rounding of the G, A − GX and Lyapunov solve
//! that the correction itself is computed with. Only sums of products are needed,
//! so the few lines of error-free transformations are written here rather than taken from a
//! double-double crate such as `twofloat`, a whole arithmetic whose operations would be
//! more to trust than the two transformations Dot2 is proved with.
//!
//! All of this happens in scaled state coordinates x = D x̃, with D diagonal and made of
//! powers of two so that scaling and unscaling are exact. D first minimises the Frobenius
//! norm of the Hamiltonian (a diagonal balancing that keeps its structure), which undoes
//! badly scaled states and weak couplings to a mode; then D makes the diagonal of the
//! solution found about one and the refinement is repeated there, so that a solution whose
//! entries span many orders of magnitude is accurate in its small entries too. Neither of the
//! two results is always the more accurate, so the one with the smaller residual in the
//! given coordinates is refined once more in those and returned when it passes there.
//!
//! When no accurate stabilizing solution comes out, PBH rank tests on the modes of A decide
//! the message: "not stabilizable" or "not detectable" only when a test establishes it
//! (no stabilizing solution exists then), "too ill-conditioned" otherwise.
//!
//! Bad input gives a typed [`RiccatiError`], never a panic.

use nalgebra::{Cholesky, Complex, DMatrix, DVector, Dyn, Schur, SymmetricEigen, SVD};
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
/// Cap on the refinement steps; from the sign function's start a handful are used.
const REFINE_MAX_STEPS: usize = 30;
/// Iteration cap of the Schur, SVD and symmetric eigen decompositions.
const EIG_MAX_ITER: usize = 10_000;
/// Largest |e| of a scaling 2^e of a state: far beyond any sensible units, and small enough
/// that the scaled data cannot overflow through the scaling alone.
const MAX_SCALE_EXP: i32 = 100;
/// Sweep cap of the balancing (each sweep moves every exponent to its best value given the
/// others, so a few sweeps usually suffice).
const BALANCE_MAX_SWEEPS: usize = 200;
/// Diagonal entries of the solution at or below this fraction of the largest are left out of
/// the equilibration: they may be rounding noise about an exact zero.
const EQUILIBRATE_FLOOR: f64 = 1e-12;
/// Smallest singular value, relative to the normalised test matrix, at or below which the
/// PBH test counts a mode as uncontrollable (unobservable): well above the rounding level of
/// an exactly uncontrollable mode, so that only a mode within rounding of uncontrollable is
/// called so; anything between is reported as ill-conditioned.
const PBH_TOL: f64 = 1e-12;
/// Band, relative to ‖A‖_F, within which a mode counts as on the imaginary axis (and as
/// unstable in the stabilizability test): about √ε, the error of a computed double eigenvalue.
const AXIS_BAND: f64 = 1e-7;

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
    /// No stabilizing solution exists: a PBH rank test found (A, B) not stabilizable or a
    /// mode of A on the imaginary axis unobservable through Q (for the filter equation:
    /// (C, A) not detectable, or such a mode not excited by W); or an input has a
    /// non-finite entry.
    #[error("no stabilizing solution: {reason}")]
    NoStabilizingSolution {
        /// What went wrong.
        reason: String,
    },
    /// The rank tests found nothing that rules a stabilizing solution out, but the solver
    /// reached no stabilizing solution with relative residual (as in [`care_residual`]) at
    /// most 1e-9: the equation is too ill-conditioned for it.
    #[error("the Riccati equation is too ill-conditioned to solve accurately: {reason} (condition estimate {condition:.1e})")]
    IllConditioned {
        /// What went wrong.
        reason: String,
        /// The condition σ_max / σ_min of the basis [W12; W22 + I] of the stable invariant
        /// subspace from which X is read (it grows with ‖X‖ and as the subspace nears one
        /// that is no graph [I; X]); if the best iterate X is stabilizing, the larger of that
        /// and the equation's relative condition estimate there, ‖L⁻¹‖ (‖Q‖ + 2‖A‖‖X‖ +
        /// ‖XGX‖) / ‖X‖ with G = BR⁻¹Bᵀ and L(Δ) = (A − GX)ᵀΔ + Δ(A − GX) (the relative
        /// error of X is about this times its relative residual). If the sign iteration
        /// failed, ‖H‖ / min |Re λ(H)| of the Hamiltonian H. A singular value or gap below
        /// ε times the largest counts as that, so the figure stays finite (about 1/ε and
        /// above means singular to working precision).
        condition: f64,
    },
}

fn no_solution(reason: impl Into<String>) -> RiccatiError {
    let reason = reason.into();
    RiccatiError::NoStabilizingSolution { reason }
}

/// Which of the two Riccati equations is being solved, for the names in error messages.
#[derive(Debug, Clone, Copy)]
enum Role {
    /// `solve_care(A, B, Q, R)`.
    Regulator,
    /// The filter equation, solved as `solve_care(Aᵀ, Cᵀ, W, V)`.
    Filter,
}

impl Role {
    /// Names of the B, Q and R roles.
    fn names(self) -> [&'static str; 3] {
        match self {
            Role::Regulator => ["B", "Q", "R"],
            Role::Filter => ["C", "W", "V"],
        }
    }

    /// The message for a mode of A that the input matrix of the equation cannot move.
    fn uncontrollable(self, mode: Complex<f64>, sigma: f64) -> String {
        let (what, how) = match self {
            Role::Regulator => ("(A, B) is not stabilizable", "uncontrollable from B"),
            Role::Filter => ("(C, A) is not detectable", "unobservable through C"),
        };
        format!(
            "{what}: the mode {} of A is {how} {}",
            fmt_mode(mode),
            pbh_figure(sigma)
        )
    }

    /// The message for a mode of A on the imaginary axis that the weight of the equation
    /// does not see.
    fn unobservable(self, mode: Complex<f64>, sigma: f64) -> String {
        let (what, how) = match self {
            Role::Regulator => ("(Q, A) is not detectable", "unobservable through Q"),
            Role::Filter => ("(A, W) is not stabilizable", "not excited by W"),
        };
        let mode = fmt_mode(mode);
        format!(
            "{what}: the mode {mode} of A on the imaginary axis is {how} {}",
            pbh_figure(sigma)
        )
    }
}

fn fmt_mode(z: Complex<f64>) -> String {
    if z.im == 0.0 {
        format!("{:.3e}", z.re)
    } else {
        format!(
            "{:.3e} {} {:.3e}i",
            z.re,
            if z.im < 0.0 { '−' } else { '+' },
            z.im.abs()
        )
    }
}

fn pbh_figure(sigma: f64) -> String {
    format!("(PBH rank test: relative smallest singular value {sigma:.1e}, at most {PBH_TOL:.0e})")
}

/// 2^k, exact for the exponents used here.
fn pow2(k: i32) -> f64 {
    2f64.powi(k)
}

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

/// How the residual of the Riccati equation is summed.
#[derive(Debug, Clone, Copy)]
enum Summation {
    /// In doubles, with G: the measure whose refinement decides whether a solution is found
    /// (its rounding at ill-conditioned equations keeps their inaccurate solutions out).
    Plain,
    /// In compensated arithmetic, from B and R: the measure that polishes a solution found
    /// and judges between candidates.
    Compensated,
}

/// Why one attempt at a solution failed, with the figure for [`RiccatiError::IllConditioned`].
struct Failure {
    reason: String,
    condition: f64,
}

/// The equation AᵀX + XA − XGX + Q = 0, G = B R⁻¹ Bᵀ, in some state coordinates; B and R
/// are kept for the rank tests and the compensated residual, in which G's own rounding
/// would count as an error of X.
struct Equation {
    a: Mat,
    b: Mat,
    g: Mat,
    q: Mat,
    r: Mat,
    r_chol: Cholesky<f64, Dyn>,
}

impl Equation {
    /// The same equation in the coordinates x = D x̃, D = diag(2^e): D⁻¹AD, D⁻¹B, D⁻¹GD⁻¹
    /// and DQD, all exact; its solution is DXD.
    fn scaled(&self, e: &[i32]) -> Self {
        let n = e.len();
        Self {
            a: Mat::from_fn(n, n, |i, j| self.a[(i, j)] * pow2(e[j] - e[i])),
            b: Mat::from_fn(n, self.b.ncols(), |i, j| self.b[(i, j)] * pow2(-e[i])),
            g: Mat::from_fn(n, n, |i, j| self.g[(i, j)] * pow2(-e[i] - e[j])),
            q: Mat::from_fn(n, n, |i, j| self.q[(i, j)] * pow2(e[i] + e[j])),
            r: self.r.clone(),
            r_chol: self.r_chol.clone(),
        }
    }

    /// H = [[A, −G], [−Q, −Aᵀ]].
    fn hamiltonian(&self) -> Mat {
        let n = self.a.nrows();
        Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => self.a[(i, j)],
            (true, false) => -self.g[(i, j - n)],
            (false, true) => -self.q[(i - n, j)],
            (false, false) => -self.a[(j - n, i - n)],
        })
    }

    /// The symmetric part of the residual matrix, summed as `sum` says, and the relative
    /// residual (the measure of [`care_residual`]).
    fn residual(&self, x: &Mat, sum: Summation) -> (Mat, f64) {
        let res = match sum {
            Summation::Plain => residual_parts(&self.a, &self.g, &self.q, x).0,
            Summation::Compensated => self.compensated_residual(x),
        };
        let res = symmetric_part(&res);
        let xgx = x * &self.g * x;
        let scale = self.q.norm() + 2.0 * self.a.norm() * x.norm() + xgx.norm();
        let rel = res.norm() / scale.max(f64::MIN_POSITIVE);
        (res, rel)
    }

    /// The residual matrix AᵀX + XA − XB R⁻¹ BᵀX + Q with every entry summed in compensated
    /// arithmetic, so that it is accurate to rounding of the residual itself rather than of
    /// its terms (at ‖X‖ ≈ 1e6 these are some 1e5 times the residual of an accurate X).
    /// XB is kept as pairs, and Y = R⁻¹BᵀX is solved with one step of refinement, also kept
    /// as pairs: with G rounded to doubles, X G X would carry G's rounding, which moves X by
    /// its condition times ε.
    fn compensated_residual(&self, x: &Mat) -> Mat {
        let (n, m) = self.b.shape();
        let xb: Vec<(f64, f64)> = (0..n * m)
            .map(|ij| {
                let (i, j) = (ij / m, ij % m);
                let mut s = CompensatedSum::default();
                for k in 0..n {
                    s.add_product(x[(i, k)], self.b[(k, j)]);
                }
                s.pair()
            })
            .collect();
        // BᵀX = (XB)ᵀ as X is symmetric.
        let bt_x = Mat::from_fn(m, n, |k, j| xb[j * m + k].0);
        let y_hi = self.r_chol.solve(&bt_x);
        let correction = Mat::from_fn(m, n, |k, j| {
            let mut s = CompensatedSum::default();
            s.add_pair(xb[j * m + k]);
            for l in 0..m {
                s.add_product(-self.r[(k, l)], y_hi[(l, j)]);
            }
            s.value()
        });
        let y_lo = self.r_chol.solve(&correction);
        Mat::from_fn(n, n, |i, j| {
            let mut s = CompensatedSum::default();
            s.add(self.q[(i, j)]);
            for k in 0..n {
                s.add_product(self.a[(k, i)], x[(k, j)]);
                s.add_product(x[(i, k)], self.a[(k, j)]);
            }
            for k in 0..m {
                let (hi, lo) = xb[i * m + k];
                s.add_pair_product((-hi, -lo), (y_hi[(k, j)], y_lo[(k, j)]));
            }
            s.value()
        })
    }

    /// Newton steps in correction form, X ← X + Δ with AₖᵀΔ + ΔAₖ = −res(X), Aₖ = A − GX (the
    /// Newton–Kleinman step, written for the small correction rather than the whole new X,
    /// so that the step's own rounding is relative to the residual), kept while each
    /// strictly lowers the relative residual, summed as `sum` says. Returns the last X kept
    /// and its residual.
    fn refine(&self, start: Mat, sum: Summation) -> (Mat, f64) {
        let (mut res, mut rel) = self.residual(&start, sum);
        let mut x = start;
        for _ in 0..REFINE_MAX_STEPS {
            let Some(delta) = solve_lyapunov(&(&self.a - &self.g * &x), &res) else {
                break;
            };
            let next = symmetric_part(&(&x + delta));
            let (next_res, next_rel) = self.residual(&next, sum);
            // Stops on a rise, a tie and NaN alike.
            if next_rel.partial_cmp(&rel) != Some(std::cmp::Ordering::Less) {
                break;
            }
            (x, res, rel) = (next, next_res, next_rel);
        }
        (x, rel)
    }

    /// Accepts X if its relative residual `rel` is at most [`RESIDUAL_TOL`] and A − GX is
    /// Hurwitz; `basis` is the condition of the basis X was read from, for the failure.
    fn accept(&self, x: &Mat, rel: f64, basis: f64) -> Result<(), Failure> {
        let closed_loop = max_real_part(&(&self.a - &self.g * x));
        let stabilizing = closed_loop.is_some_and(|re| re < 0.0);
        let reason = if rel.is_nan() || rel > RESIDUAL_TOL {
            format!("the relative residual after refinement, {rel:.1e}, is above 1e-9")
        } else if let Some(re) = closed_loop.filter(|_| !stabilizing) {
            format!(
                "the solution found is not stabilizing (closed-loop eigenvalue with real part {re:.1e})"
            )
        } else if closed_loop.is_none() {
            "the closed-loop eigenvalues did not converge".into()
        } else {
            return Ok(());
        };
        // At an iterate that is not stabilizing, L may be singular and says nothing.
        let condition = if stabilizing {
            basis.max(self.condition(x))
        } else {
            basis
        };
        Err(Failure { reason, condition })
    }

    /// The relative condition estimate documented at [`RiccatiError::IllConditioned`].
    fn condition(&self, x: &Mat) -> f64 {
        let op = lyapunov_operator(&(&self.a - &self.g * x));
        let Some(svd) = SVD::try_new(op, false, false, f64::EPSILON, EIG_MAX_ITER) else {
            return f64::INFINITY;
        };
        let sv = &svd.singular_values;
        let xgx = x * &self.g * x;
        let scale = self.q.norm() + 2.0 * self.a.norm() * x.norm() + xgx.norm();
        let condition = scale / (sv.min().max(f64::EPSILON * sv.max()) * x.norm());
        if condition.is_nan() {
            f64::INFINITY
        } else {
            condition
        }
    }

    /// Exponents e of the scaling D = diag(2^e) that minimise the Frobenius norm of the
    /// scaled Hamiltonian, one state at a time over powers of two (the norm is convex in e,
    /// so each move finds the best power for that state and every move lowers the norm).
    /// A state whose entries would all shrink, or all grow, without bound is left alone.
    fn balancing(&self) -> Vec<i32> {
        let n = self.a.nrows();
        let mut e = vec![0i32; n];
        for _ in 0..BALANCE_MAX_SWEEPS {
            let mut moved = false;
            for i in 0..n {
                // Scaling state i by a further 2^k scales these sums of squares of the
                // Hamiltonian's entries by 4^−k, 4^k, 16^−k and 16^k.
                let (mut shrink, mut grow) = (0.0, 0.0);
                for j in (0..n).filter(|&j| j != i) {
                    let a_ij = self.a[(i, j)] * pow2(e[j] - e[i]);
                    let a_ji = self.a[(j, i)] * pow2(e[i] - e[j]);
                    let g_ij = self.g[(i, j)] * pow2(-e[i] - e[j]);
                    let q_ij = self.q[(i, j)] * pow2(e[i] + e[j]);
                    // A appears twice in H (as A and −Aᵀ), G and Q once each but symmetric.
                    shrink += 2.0 * (a_ij * a_ij + g_ij * g_ij);
                    grow += 2.0 * (a_ji * a_ji + q_ij * q_ij);
                }
                let g_ii = (self.g[(i, i)] * pow2(-2 * e[i])).powi(2);
                let q_ii = (self.q[(i, i)] * pow2(2 * e[i])).powi(2);
                if shrink + g_ii == 0.0 || grow + q_ii == 0.0 {
                    continue;
                }
                let cost = |k: i32| {
                    let f = pow2(2 * k);
                    shrink / f + grow * f + g_ii / (f * f) + q_ii * f * f
                };
                let mut k = 0;
                while e[i] + k < MAX_SCALE_EXP && cost(k + 1) < cost(k) {
                    k += 1;
                }
                while k <= 0 && e[i] + k > -MAX_SCALE_EXP && cost(k - 1) < cost(k) {
                    k -= 1;
                }
                if k != 0 {
                    e[i] += k;
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
        e
    }
}

/// The exponents, from coordinates `e` in which the solution is `x`, that bring each
/// diagonal entry of the solution to within a factor of two of one; entries at or below
/// [`EQUILIBRATE_FLOOR`] times the largest keep their exponent.
fn equilibrated(e: &[i32], x: &Mat) -> Vec<i32> {
    let top = x.diagonal().amax();
    let mut out = e.to_vec();
    for (i, out) in out.iter_mut().enumerate() {
        let d = x[(i, i)];
        if d.is_finite() && d > EQUILIBRATE_FLOOR * top {
            // A further 2^k on state i scales x_ii by 4^k.
            let k = (-0.5 * d.log2()).round() as i32;
            *out = (*out + k).clamp(-MAX_SCALE_EXP, MAX_SCALE_EXP);
        }
    }
    out
}

/// The solution `x` of coordinates `from` in coordinates `to` (exact: powers of two).
fn rescaled(x: &Mat, from: &[i32], to: &[i32]) -> Mat {
    let n = x.nrows();
    Mat::from_fn(n, n, |i, j| {
        x[(i, j)] * pow2(to[i] - from[i] + to[j] - from[j])
    })
}

/// A validated CARE  AᵀP + PA − P G P + Q = 0  with G = B R⁻¹ Bᵀ.
struct Care {
    eq: Equation,
    /// R⁻¹ Bᵀ (m × n).
    rinv_bt: Mat,
    role: Role,
}

impl Care {
    fn new(a: &Mat, b: &Mat, q: &Mat, r: &Mat, role: Role) -> Result<Self, RiccatiError> {
        let [b_name, q_name, r_name] = role.names();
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
            eq: Equation {
                a,
                b,
                g,
                q,
                r,
                r_chol: chol,
            },
            rinv_bt,
            role,
        })
    }

    /// Stabilizing solution, tried in the balanced coordinates, then in the given ones.
    fn solve(&self) -> Result<Mat, RiccatiError> {
        let n = self.eq.a.nrows();
        // With Q = 0 and A Hurwitz the stabilizing solution is exactly zero, and the
        // relative residual could not certify a rounding-level P there.
        let q_zero = self.eq.q.iter().all(|&x| x == 0.0);
        if q_zero && max_real_part(&self.eq.a).is_some_and(|re| re < 0.0) {
            return Ok(Mat::zeros(n, n));
        }
        let (given, balanced) = (vec![0; n], self.eq.balancing());
        let failure = match self.attempt(&balanced) {
            Ok(p) => return Ok(p),
            Err(failure) => failure,
        };
        // The balancing is a heuristic, so the data as given get a try of their own.
        if balanced != given {
            if let Ok(p) = self.attempt(&given) {
                return Ok(p);
            }
        }
        match rank_test(&self.eq.scaled(&balanced), self.role) {
            Some(reason) => Err(no_solution(reason)),
            None => Err(RiccatiError::IllConditioned {
                reason: failure.reason,
                condition: failure.condition,
            }),
        }
    }

    /// Sign function, least squares and refinement in the coordinates `e`, then refinement
    /// again in the coordinates that equilibrate the solution's diagonal, both with the
    /// residual in doubles. The attempt succeeds if the equilibrated result passes in its
    /// coordinates or the result of `e` in its. Both results are then refined with the
    /// compensated residual, the one with the smaller compensated residual in the given
    /// coordinates is refined there too and returned if it passes there; otherwise the
    /// result that passed.
    fn attempt(&self, e: &[i32]) -> Result<Mat, Failure> {
        use Summation::{Compensated, Plain};
        let given = vec![0; e.len()];
        let eq = self.eq.scaled(e);
        let h = eq.hamiltonian();
        let sign = matrix_sign(&h).map_err(|reason| Failure {
            reason,
            condition: hamiltonian_condition(&h),
        })?;
        let (start, basis) = graph_solution(&sign)?;
        let (p, rel) = eq.refine(start, Plain);
        let equilibrated = equilibrated(e, &p);
        let second = (equilibrated != e).then(|| {
            let eq2 = self.eq.scaled(&equilibrated);
            let (p2, rel2) = eq2.refine(rescaled(&p, e, &equilibrated), Plain);
            let passed = eq2.accept(&p2, rel2, basis).is_ok();
            (eq2, p2, passed)
        });
        let passed = match &second {
            Some((_, p2, true)) => rescaled(p2, &equilibrated, &given),
            _ => {
                eq.accept(&p, rel, basis)?;
                rescaled(&p, e, &given)
            }
        };
        let polished =
            std::iter::once(rescaled(&eq.refine(p, Compensated).0, e, &given)).chain(second.map(
                |(eq2, p2, _)| rescaled(&eq2.refine(p2, Compensated).0, &equilibrated, &given),
            ));
        // A NaN residual ranks last.
        let key = |r: f64| if r.is_nan() { f64::INFINITY } else { r };
        let best = polished
            .map(|x| (self.eq.residual(&x, Compensated).1, x))
            .min_by(|(r1, _), (r2, _)| key(*r1).total_cmp(&key(*r2)));
        if let Some((_, best)) = best {
            let (x, rel_given) = self.eq.refine(best, Compensated);
            if self.eq.accept(&x, rel_given, basis).is_ok() {
                return Ok(x);
            }
        }
        Ok(passed)
    }
}

/// The PBH rank tests that establish that no stabilizing solution exists: a mode of A
/// with real part ≥ −band that B cannot move, or a mode within the band of the imaginary
/// axis that Q does not see. Each block of the test matrix is normalised (A − λI by ‖A‖_F,
/// each column of B, Q's square root by its largest singular value) so that the
/// singular-value test does not depend on units. `None` if no test fails.
fn rank_test(eq: &Equation, role: Role) -> Option<String> {
    let n = eq.a.nrows();
    let modes = Schur::try_new(eq.a.clone(), f64::EPSILON, EIG_MAX_ITER)?.complex_eigenvalues();
    let a_norm = eq.a.norm().max(f64::MIN_POSITIVE);
    let b_cols: Vec<_> =
        eq.b.column_iter()
            .filter(|c| c.norm() > 0.0)
            .map(|c| c / c.norm())
            .collect();
    // Q = CᵀC with the rows of C the eigenvectors scaled by √(λₖ / λ_max); eigenvalues at
    // rounding level are dropped, as they may be noise about an exact zero.
    let eig = SymmetricEigen::try_new(eq.q.clone(), f64::EPSILON, EIG_MAX_ITER)?;
    let top = eig.eigenvalues.max();
    let c_rows: Vec<_> = (0..n)
        .filter(|&k| eig.eigenvalues[k] > n as f64 * f64::EPSILON * top)
        .map(|k| eig.eigenvectors.column(k).transpose() * (eig.eigenvalues[k] / top).sqrt())
        .collect();
    let band = AXIS_BAND * a_norm;
    let shifted = |mode: Complex<f64>| {
        DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j { mode } else { Complex::new(0.0, 0.0) };
            (Complex::new(eq.a[(i, j)], 0.0) - diagonal) / a_norm
        })
    };
    let smallest = |m: DMatrix<Complex<f64>>| {
        SVD::try_new(m, false, false, f64::EPSILON, EIG_MAX_ITER)
            .map_or(f64::INFINITY, |svd| svd.singular_values.min())
    };
    for &mode in modes.iter() {
        if mode.re >= -band {
            let m = b_cols.len();
            let mut test = DMatrix::zeros(n, n + m);
            test.columns_mut(0, n).copy_from(&shifted(mode));
            for (k, c) in b_cols.iter().enumerate() {
                test.column_mut(n + k)
                    .copy_from(&c.map(|x| Complex::new(x, 0.0)));
            }
            let sigma = smallest(test);
            if sigma <= PBH_TOL {
                return Some(role.uncontrollable(mode, sigma));
            }
        }
        if mode.re.abs() <= band {
            let p = c_rows.len();
            let mut test = DMatrix::zeros(n + p, n);
            test.rows_mut(0, n).copy_from(&shifted(mode));
            for (k, r) in c_rows.iter().enumerate() {
                test.row_mut(n + k)
                    .copy_from(&r.map(|x| Complex::new(x, 0.0)));
            }
            let sigma = smallest(test);
            if sigma <= PBH_TOL {
                return Some(role.unobservable(mode, sigma));
            }
        }
    }
    None
}

/// ‖H‖_F / min |Re λ(H)|: large when the Hamiltonian has eigenvalues near the imaginary axis.
fn hamiltonian_condition(h: &Mat) -> f64 {
    let Some(schur) = Schur::try_new(h.clone(), f64::EPSILON, EIG_MAX_ITER) else {
        return f64::INFINITY;
    };
    let eigs = schur.complex_eigenvalues();
    let gap = eigs
        .iter()
        .map(|z| z.re.abs())
        .fold(f64::INFINITY, f64::min);
    h.norm() / gap.max(f64::EPSILON * h.norm())
}

/// Matrix sign function by the determinant-scaled Newton iteration.
fn matrix_sign(h: &Mat) -> Result<Mat, String> {
    let singular = || "singular sign iterate (Hamiltonian eigenvalues on the imaginary axis)";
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
            return Err(singular().into());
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
    Err("sign iteration did not converge (Hamiltonian eigenvalues near the imaginary axis)".into())
}

/// Solves [W12; W22 + I] P = −[W11 + I; W21] by SVD least squares and symmetrises; also
/// returns the condition σ_max / σ_min of the left side. A nearly rank-deficient left side
/// (P large, or no graph at all) is not refused here: the refinement and the final checks
/// judge the result.
fn graph_solution(w: &Mat) -> Result<(Mat, f64), Failure> {
    let n = w.nrows() / 2;
    // W + I = [[W11 + I, W12], [W21, W22 + I]]: its right block column is the matrix,
    // its left one the negated right-hand side.
    let w_plus_i = w + Mat::identity(2 * n, 2 * n);
    let lhs = w_plus_i.columns(n, n).into_owned();
    let rhs = -w_plus_i.columns(0, n);
    let failure = |reason: &str| Failure {
        reason: reason.into(),
        condition: f64::INFINITY,
    };
    let svd = SVD::try_new(lhs, true, true, f64::EPSILON, EIG_MAX_ITER)
        .ok_or_else(|| failure("the SVD of the stable subspace did not converge"))?;
    let (s_max, s_min) = (svd.singular_values.max(), svd.singular_values.min());
    let p = svd.solve(&rhs, f64::EPSILON * s_max).map_err(failure)?;
    Ok((symmetric_part(&p), s_max / s_min.max(f64::EPSILON * s_max)))
}

/// The matrix of X ↦ AₖᵀX + XAₖ acting on column-stacked X.
fn lyapunov_operator(ak: &Mat) -> Mat {
    let n = ak.nrows();
    let (id, akt) = (Mat::identity(n, n), ak.transpose());
    id.kronecker(&akt) + akt.kronecker(&id)
}

/// Solves Akᵀ X + X Ak + rhs = 0 by Kronecker vectorisation and LU.
fn solve_lyapunov(ak: &Mat, rhs: &Mat) -> Option<Mat> {
    let n = ak.nrows();
    let v = lyapunov_operator(ak)
        .lu()
        .solve(&DVector::from_column_slice((-rhs).as_slice()))?;
    let x = Mat::from_column_slice(n, n, v.as_slice());
    x.iter().all(|e| e.is_finite()).then(|| symmetric_part(&x))
}

/// A sum of terms and products kept as an unevaluated pair `sum + error` by error-free
/// transformations (Knuth's TwoSum, and TwoProduct by a fused multiply-add): the compensated
/// dot product Dot2 of Ogita, Rump & Oishi (SIAM J. Sci. Comput. 26, 2005), whose result is
/// as accurate as if computed in twice the working precision and then rounded.
#[derive(Clone, Copy, Default)]
struct CompensatedSum {
    sum: f64,
    error: f64,
}

impl CompensatedSum {
    /// Adds `x`, keeping the rounding error of the addition.
    fn add(&mut self, x: f64) {
        let sum = self.sum + x;
        let x_part = sum - self.sum;
        self.error += (self.sum - (sum - x_part)) + (x - x_part);
        self.sum = sum;
    }

    /// Adds `a·b`, keeping the rounding errors of the product and of the addition.
    /// `mul_add` is the correctly rounded fused multiply-add on every target (in software
    /// where the CPU has none), so the result is the same everywhere.
    fn add_product(&mut self, a: f64, b: f64) {
        let product = a * b;
        self.add(product);
        self.error += a.mul_add(b, -product);
    }

    /// Adds the pair `hi + lo`.
    fn add_pair(&mut self, (hi, lo): (f64, f64)) {
        self.add(hi);
        self.error += lo;
    }

    /// Adds the product of the pairs `a` and `b`: the cross terms with a `lo` are at rounding
    /// level of the result already, so their own rounding is negligible.
    fn add_pair_product(&mut self, a: (f64, f64), b: (f64, f64)) {
        self.add_product(a.0, b.0);
        self.error += a.0 * b.1 + a.1 * b.0;
    }

    /// The sum rounded to the nearest double (to within an ulp).
    fn value(self) -> f64 {
        self.sum + self.error
    }

    /// The sum as the pair `hi + lo`, `hi` its rounded value.
    fn pair(self) -> (f64, f64) {
        let hi = self.sum + self.error;
        (hi, self.error - (hi - self.sum))
    }
}

/// The residual matrix AᵀP + PA − PGP + Q and its relative size as in [`care_residual`].
fn residual_parts(a: &Mat, g: &Mat, q: &Mat, p: &Mat) -> (Mat, f64) {
    let pgp = p * g * p;
    let res = a.transpose() * p + p * a - &pgp + q;
    let scale = q.norm() + 2.0 * a.norm() * p.norm() + pgp.norm();
    let rel = res.norm() / scale.max(f64::MIN_POSITIVE);
    (res, rel)
}

fn relative_residual(a: &Mat, g: &Mat, q: &Mat, p: &Mat) -> f64 {
    residual_parts(a, g, q, p).1
}

/// Stabilizing solution P (symmetric, PSD) of the continuous-time algebraic Riccati
/// equation `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0`, for n = A.nrows() in 1..=8, B n×m,
/// Q n×n symmetric PSD, R m×m symmetric positive definite.
///
/// "Stabilizing" means that A − B R⁻¹ Bᵀ P is Hurwitz; this is checked before returning,
/// as is a relative residual ([`care_residual`]) of at most 1e-9.
///
/// A stabilizing solution exists exactly when (A, B) is stabilizable and no mode of A on
/// the imaginary axis is unobservable through Q. [`RiccatiError::NoStabilizingSolution`]
/// says that one of these fails only when a PBH rank test shows it (to within a relative
/// singular value of 1e-12); a problem the solver cannot do that passes the tests gives
/// [`RiccatiError::IllConditioned`] instead.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    Care::new(a, b, q, r, Role::Regulator)?.solve()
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
    let care = Care::new(a, b, q, r, Role::Regulator)?;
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
    let care = Care::new(&a.transpose(), &c.transpose(), w, v, Role::Filter)?;
    // rinv_bt = V⁻¹ C, so (V⁻¹ C Σ)ᵀ = Σ Cᵀ V⁻¹.
    Ok((&care.rinv_bt * care.solve()?).transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::dmatrix;
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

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
    fn compensated_sums_keep_what_plain_doubles_round_away() {
        // 1e16 + 1 − 1e16 is 0 in doubles (1e16 + 1 rounds to 1e16); exactly 1.
        let mut s = CompensatedSum::default();
        for x in [1e16, 1.0, -1e16] {
            s.add(x);
        }
        assert_eq!(s.value(), 1.0);
        // (1 + 2⁻³⁰)(1 − 2⁻³⁰) − 1 = −2⁻⁶⁰, where the rounded product is exactly 1.
        let (a, b) = (1.0 + pow2(-30), 1.0 - pow2(-30));
        assert_eq!(a * b, 1.0);
        let mut s = CompensatedSum::default();
        s.add_product(a, b);
        s.add(-1.0);
        assert_eq!(s.value(), -pow2(-60));
        // As a pair, 1 + 2⁻⁶⁰ keeps its low part; the product of two such pairs, less 1,
        // is 2⁻⁵⁹ to within the dropped 2⁻¹²⁰.
        let mut s = CompensatedSum::default();
        s.add(1.0);
        s.add(pow2(-60));
        assert_eq!(s.pair(), (1.0, pow2(-60)));
        let mut t = CompensatedSum::default();
        t.add_pair_product(s.pair(), s.pair());
        t.add(-1.0);
        assert_eq!(t.value(), pow2(-59));
    }

    #[test]
    fn refinement_recovers_from_a_perturbed_start() {
        let (a, b) = double_integrator();
        let care = Care::new(&a, &b, &Mat::identity(2, 2), &s(1.0), Role::Regulator).unwrap();
        let exact = dmatrix![3f64.sqrt(), 1.0; 1.0, 3f64.sqrt()];
        let start = &exact * (1.0 + 1e-5);
        let (p, res) = care.eq.refine(start.clone(), Summation::Plain);
        println!(
            "refinement: residual {:.1e} -> {res:.1e}",
            care.eq.residual(&start, Summation::Plain).1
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
    fn unstabilizable_or_undetectable_systems_are_rejected_as_such() {
        let (a, b) = double_integrator();
        let (q, r) = (Mat::identity(2, 2), s(1.0));
        // A rotation hides the uncontrollable unstable mode of diag(1, −1) in dense data.
        let (c, sn) = (0.6, 0.8);
        let rot = dmatrix![c, -sn; sn, c];
        let hidden = &rot * dmatrix![1.0, 0.0; 0.0, -1.0] * rot.transpose();
        // An undamped oscillator the input cannot reach, beside a controlled stable state.
        let oscillator = dmatrix![0.0, 1.0, 0.0; -1.0, 0.0, 0.0; 0.0, 0.0, -1.0];
        // The same unreachable unstable mode with the states in units 1e-3 to 1e3 apart.
        let t = Mat::from_diagonal(&DVector::from_vec(vec![1e-3, 1.0, 1e3]));
        let t_inv = t.clone().try_inverse().unwrap();
        let unreachable = dmatrix![1.0, 0.0, 0.0; 0.5, -1.0, 0.3; -0.2, 0.4, -2.0];
        let cases = [
            // The unstable second state cannot be reached from u.
            (
                solve_care(&Mat::identity(2, 2), &dmatrix![1.0; 0.0], &q, &r),
                "(A, B) is not stabilizable",
            ),
            (
                solve_care(&hidden, &(&rot * dmatrix![0.0; 1.0]), &q, &r),
                "(A, B) is not stabilizable",
            ),
            (
                solve_care(
                    &oscillator,
                    &dmatrix![0.0; 0.0; 1.0],
                    &Mat::identity(3, 3),
                    &r,
                ),
                "(A, B) is not stabilizable",
            ),
            (
                solve_care(
                    &(&t_inv * &unreachable * &t),
                    &(&t_inv * dmatrix![0.0; 1.0; 1.0]),
                    &(&t * &t),
                    &r,
                ),
                "(A, B) is not stabilizable",
            ),
            // Q = 0: the double integrator's modes at the origin are unobservable.
            (
                solve_care(&a, &b, &Mat::zeros(2, 2), &r),
                "(Q, A) is not detectable",
            ),
            // Velocity measured only: the drifting position is not detectable.
            (
                kalman_gain(&a, &dmatrix![0.0, 1.0], &q, &r),
                "(C, A) is not detectable",
            ),
            // No process noise: the filter equation's weight W sees nothing.
            (
                kalman_gain(&a, &dmatrix![1.0, 0.0], &Mat::zeros(2, 2), &r),
                "(A, W) is not stabilizable",
            ),
        ];
        for (got, want) in cases {
            println!("{got:?}");
            match got {
                Err(RiccatiError::NoStabilizingSolution { reason }) => {
                    assert!(reason.contains(want), "{reason}: expected {want}")
                }
                other => panic!("{other:?}: expected {want}"),
            }
        }
    }

    /// A dyadic orthogonal n × n matrix (n ≥ 4): Hadamard/2 blocks on the first and on the
    /// last four coordinates around a random permutation, then random signs.
    fn dyadic_orthogonal(rng: &mut ChaCha8Rng, n: usize) -> Mat {
        let h4 = dmatrix![
            1.0, 1.0, 1.0, 1.0;
            1.0, -1.0, 1.0, -1.0;
            1.0, 1.0, -1.0, -1.0;
            1.0, -1.0, -1.0, 1.0
        ] * 0.5;
        let block = |at: usize| {
            let mut t = Mat::identity(n, n);
            t.view_mut((at, at), (4, 4)).copy_from(&h4);
            t
        };
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(rng);
        let p = Mat::from_fn(n, n, |i, j| f64::from(u8::from(perm[i] == j)));
        let signs = DVector::from_fn(n, |_, _| if rng.random_bool(0.5) { 1.0 } else { -1.0 });
        block(0) * p * block(n - 4) * Mat::from_diagonal(&signs)
    }

    /// A CARE whose data are exact in f64 and whose exact stabilizing solution X is known:
    /// in coordinates where X₀ = diag(2^k), k ∈ 0..=2, draw B₀, Q₀ = CᵀC + I and a skew N
    /// of small integers, set X₀Aₖ = −(X₀G₀X₀ + β²Q₀)/2 + N, so that X₀Aₖ + AₖᵀX₀ ≺ 0 makes
    /// Aₖ Hurwitz, and A₀ = Aₖ + G₀X₀, which makes X₀ solve the CARE of (A₀, B₀, β²Q₀, I).
    /// Rotating by a dyadic orthogonal T and scaling B by β (a power of two) gives the CARE
    /// of (TᵀA₀T, βTᵀB₀, TᵀQ₀T, I) with solution TᵀX₀T / β². Returns (A, B, Q, R, X).
    fn exact_system(rng: &mut ChaCha8Rng, n: usize, beta: f64) -> (Mat, Mat, Mat, Mat, Mat) {
        let mut int = |r: usize, c: usize, k: i32| {
            Mat::from_fn(r, c, |_, _| f64::from(rng.random_range(-k..=k)))
        };
        let (b0, c, skew) = (int(n, 2, 2), int(n, n, 1), int(n, n, 2));
        let q0 = c.tr_mul(&c) + Mat::identity(n, n);
        let x0 = DVector::from_fn(n, |_, _| pow2(rng.random_range(0..=2)));
        let x0 = Mat::from_diagonal(&x0);
        let g0 = &b0 * b0.transpose();
        let w = -(&x0 * &g0 * &x0 + &q0 * (beta * beta)) * 0.5 + (&skew - skew.transpose());
        let a0 = Mat::from_fn(n, n, |i, j| w[(i, j)] / x0[(i, i)]) + &g0 * &x0;
        let t = dyadic_orthogonal(rng, n);
        let a = t.transpose() * a0 * &t;
        let b = t.transpose() * b0 * beta;
        let q = t.transpose() * q0 * &t;
        let x = t.transpose() * x0 * &t / (beta * beta);
        (a, b, q, Mat::identity(2, 2), x)
    }

    #[test]
    fn exactly_known_large_solutions_are_reached_to_rounding_level() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        // β = 2^−9 gives ‖X‖ ≈ 1e6, β = 2^−16 ‖X‖ ≈ 1e10.
        for beta in [pow2(-9), pow2(-16)] {
            let (mut read_off, mut solved, mut residual) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..50 {
                let (a, b, q, r, x) = exact_system(&mut rng, 6, beta);
                let case = format!("β = {beta:e}, system {k}");
                // Every product and sum is exact, so the exact solution leaves no residual.
                let g = &b * b.transpose();
                let exact_residual = a.transpose() * &x + &x * &a - &x * &g * &x + &q;
                assert_eq!(exact_residual.amax(), 0.0, "{case}");
                let care = Care::new(&a, &b, &q, &r, Role::Regulator).unwrap();
                let sign = matrix_sign(&care.eq.hamiltonian()).unwrap();
                let (start, _) = graph_solution(&sign).ok().unwrap();
                read_off = read_off.max((&start - &x).norm() / x.norm());
                let p = solve_care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{case}: {e}"));
                let error = (&p - &x).norm() / x.norm();
                assert!(error < 1e-11, "{case}: relative error {error:e}");
                let res = care_residual(&a, &b, &q, &r, &p);
                assert!(res < 1e-13, "{case}: residual {res:e}");
                assert_hurwitz(&(&a - &g * &p));
                (solved, residual) = (solved.max(error), residual.max(res));
            }
            println!(
                "β = {beta:e}: worst relative error {read_off:.1e} read off, {solved:.1e} \
                 solved (residual {residual:.1e})"
            );
        }
    }

    #[test]
    fn random_systems_with_large_solutions_have_rounding_level_residuals() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (q, r) = (Mat::identity(6, 6), Mat::identity(2, 2));
        let (mut worst, mut smallest) = (0.0f64, f64::INFINITY);
        for k in 0..50 {
            // Unstable modes and a weak input: the solution is large.
            let a = Mat::from_fn(6, 6, |_, _| 3.0 * rng.random_range(-1.0..1.0));
            let b = Mat::from_fn(6, 2, |_, _| 1e-3 * rng.random_range(-1.0..1.0));
            let p = solve_care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("system {k}: {e}"));
            let res = care_residual(&a, &b, &q, &r, &p);
            assert!(res < 1e-13, "system {k}: residual {res:e}");
            assert_eq!(p, p.transpose());
            let min_eig = p.clone().symmetric_eigen().eigenvalues.min();
            assert!(
                min_eig > -1e-12 * p.norm(),
                "system {k}: P not PSD: {min_eig}"
            );
            assert_hurwitz(&(&a - &b * lqr_gain(&a, &b, &q, &r).unwrap()));
            (worst, smallest) = (worst.max(res), smallest.min(p.norm()));
        }
        assert!(smallest > 1e6, "{smallest:e}");
        println!("50 random systems, ‖P‖ ≥ {smallest:.1e}: worst relative residual {worst:.1e}");
    }

    #[test]
    fn weak_couplings_to_an_unstable_mode_are_solved_entrywise() {
        // A = [[1, ε], [0, −1]], B = [0; 1], Q = I, R = 1: the unstable mode is reached only
        // through ε. In x₁ = ε x̃₁ the equation has A = [[1, 1], [0, −1]] and Q = diag(ε², 1),
        // whose solution [[x, y], [y, z]] has z² = 3 + 2√(2 + ε²), y = z + (z² − 1)/2 and
        // x = yz; so P = [[yz/ε², y/ε], [y/ε, z]].
        for eps in [1e-5f64, 1e-7] {
            let a = dmatrix![1.0, eps; 0.0, -1.0];
            let b = dmatrix![0.0; 1.0];
            let z = (3.0 + 2.0 * (2.0 + eps * eps).sqrt()).sqrt();
            let y = z + (z * z - 1.0) / 2.0;
            let exact = dmatrix![y * z / (eps * eps), y / eps; y / eps, z];
            let p = solve_care(&a, &b, &Mat::identity(2, 2), &s(1.0)).unwrap();
            let error = (&p - &exact).component_div(&exact).amax();
            println!(
                "coupling {eps:e}: ‖P‖ = {:.1e}, entrywise error {error:.1e}",
                p.norm()
            );
            assert!(error < 1e-13, "coupling {eps:e}: {error:e}");
        }
    }

    #[test]
    fn states_scaled_over_six_decades_are_solved_entrywise() {
        // A well-conditioned 5-state CARE with known solution X, in units T = diag(1e-3,
        // 10^-1.5, 1, 10^1.5, 1e3) (and reversed): x = T x', so the data are T⁻¹AT, T⁻¹B,
        // TQT and the solution is TXT, with entries twelve decades apart. The error is
        // measured as |ΔP_ij| / √(P_ii P_jj), which no diagonal scaling changes.
        let mut worst: f64 = 0.0;
        for seed in 0..20u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (a, b, q, r, x) = exact_system(&mut rng, 5, pow2(-4 * (seed % 3) as i32));
            for reversed in [false, true] {
                let t = DVector::from_fn(5, |i, _| {
                    let decades = -3.0 + 1.5 * i as f64;
                    10f64.powf(if reversed { -decades } else { decades })
                });
                let (t, t_inv) = (
                    Mat::from_diagonal(&t),
                    Mat::from_diagonal(&t.map(|t| 1.0 / t)),
                );
                let exact = &t * &x * &t;
                let p = solve_care(&(&t_inv * &a * &t), &(&t_inv * &b), &(&t * &q * &t), &r)
                    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
                let error = Mat::from_fn(5, 5, |i, j| {
                    (p[(i, j)] - exact[(i, j)]).abs() / (exact[(i, i)] * exact[(j, j)]).sqrt()
                })
                .max();
                assert!(error < 1e-12, "seed {seed}, reversed {reversed}: {error:e}");
                worst = worst.max(error);
            }
        }
        println!("states scaled 1e-3..1e3: worst scaled entrywise error {worst:.1e}");
    }

    #[test]
    fn ill_conditioned_stabilizable_systems_are_not_called_unstabilizable() {
        // Two unstable modes 1 and 1 + δ driven by one input are controllable for δ ≠ 0, but
        // P grows like 1/δ² with cancellation between its entries; no diagonal scaling helps.
        let b = dmatrix![1.0; 1.0];
        let q = Mat::identity(2, 2);
        let a = |delta: f64| dmatrix![1.0, 0.0; 0.0, 1.0 + delta];
        let p = solve_care(&a(1e-3), &b, &q, &s(1.0)).unwrap();
        assert!(care_residual(&a(1e-3), &b, &q, &s(1.0), &p) < 1e-11);
        for delta in [1e-5, 1e-6, 1e-9] {
            let err = solve_care(&a(delta), &b, &q, &s(1.0)).unwrap_err();
            println!("δ = {delta:e}: {err}");
            assert!(err.to_string().contains("too ill-conditioned"), "{err}");
            match err {
                RiccatiError::IllConditioned { condition, .. } => {
                    assert!(condition > 1e8, "δ = {delta:e}: {condition:e}")
                }
                other => panic!("δ = {delta:e}: {other:?}"),
            }
        }
    }
}
