//! Physics checks of the simulator against closed-form solutions.
//!
//! Every expected value here is derived from the equations of motion (the nominal plant
//! `q1' = q2`, `q2' = sat₁(u)`), never copied from the paper's tables.

use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::experiment::{initial_conditions, Condition, Runner};
use naive_control::plant::{DoubleIntegrator, PlantModel};
use naive_control::sim::{Outcome, RunResult, SimConfig, Trajectory, TrajectoryRecorder};
use std::f64::consts::FRAC_PI_2;

/// Build `id` with its nominal tuning and the given overrides.
fn build(id: ControllerId, overrides: &[(&str, f64)]) -> AnyController {
    let mut params = id.nominal_params();
    for &(name, value) in overrides {
        params.set(name, value).expect("a valid override");
    }
    id.build(&params).expect("a valid controller")
}

/// Settings with step `dt` and horizon `horizon`.
fn config(dt: f64, horizon: f64) -> SimConfig {
    SimConfig::new(dt, horizon).expect("valid settings")
}

/// One run with every sample recorded.
fn recorded(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: [f64; 2],
) -> (RunResult, Trajectory) {
    let expected = (config.horizon / config.dt) as usize + 2;
    let mut recorder = TrajectoryRecorder::new(1, expected);
    let run = Runner::condition(
        &Condition::on(PlantModel::Rigid(*plant)),
        controller,
        config,
    )
    .record(initial, &mut recorder);
    (run, recorder.finish())
}

fn norm(x: [f64; 2]) -> f64 {
    x[0].hypot(x[1])
}

// ---------------------------------------------------------------------------------------------
// Minimum-time law, pure sign.
// ---------------------------------------------------------------------------------------------

/// Time for the bang–bang law (8) with `u_max = 1`, `m = 1` to bring `(q1, q2)` to the origin.
///
/// Above the switching curve (`σ = q1 + q2|q2|/2 > 0`) the law applies `u = −1` until the state
/// meets the branch `q1 = q2²/2, q2 < 0`, then `u = +1` along it: `T = q2 + 2√(q1 + q2²/2)`.
/// Below it the mirror image: `T = −q2 + 2√(−q1 + q2²/2)`.
fn minimum_time(q1: f64, q2: f64) -> f64 {
    let sigma = q1 + 0.5 * q2 * q2.abs();
    if sigma > 0.0 {
        q2 + 2.0 * (q1 + 0.5 * q2 * q2).sqrt()
    } else {
        -q2 + 2.0 * (-q1 + 0.5 * q2 * q2).sqrt()
    }
}

/// Time-to-go at which the last arc of the bang–bang motion is at distance `r` from the origin.
///
/// On the last arc, `τ` before arrival, `|q2| = τ` and `|q1| = τ²/2`, so `τ⁴/4 + τ² = r²`:
/// `τ² = 2(√(1 + r²) − 1)`.
fn time_to_go_at_radius(r: f64) -> f64 {
    (2.0 * ((1.0 + r * r).sqrt() - 1.0)).sqrt()
}

/// First time the recorded body enters the circle of radius `r`, interpolated linearly in the
/// norm between the two samples that bracket the entry.
fn first_entry(trajectory: &Trajectory, r: f64) -> Option<f64> {
    let i = trajectory.body.iter().position(|&b| norm(b) <= r)?;
    if i == 0 {
        return Some(trajectory.t[0]);
    }
    let (r0, r1) = (norm(trajectory.body[i - 1]), norm(trajectory.body[i]));
    let frac = (r0 - r) / (r0 - r1);
    Some(trajectory.t[i - 1] + frac * (trajectory.t[i] - trajectory.t[i - 1]))
}

/// The pure-sign minimum-time law reaches a small neighbourhood of the origin at the time
/// predicted by the closed form, from both sides of the switching curve.
///
/// Radius and tolerance: with `dt = 1e-4` the discrete sign law slides along the switching
/// curve in a chattering sliding mode, inside a band of width O(dt) around it, so near the
/// origin the state is only known to within ~1e-4 of the ideal motion. The entry radius
/// `r = 1e-2` is two orders of magnitude larger than that band, so the entry happens on the
/// clean last arc; its analytic time is `T − τ(r)`, with `τ(r) ≈ r` the time-to-go from radius
/// `r` on that arc. The tolerance, 1 ms = ten steps, covers the O(dt) timing error of each of
/// the two switching events and the sliding band with margin (the measured errors are below
/// 0.1 ms), while a switching curve only 2.5 % off (`√(1.9|q1|)` for `√(2|q1|)`) already
/// moves the entry by more than that.
#[test]
fn pure_sign_minimum_time_law_arrives_at_the_closed_form_time() {
    let law = build(ControllerId::MinimumTime, &[("slope", 0.0)]);
    let plant = DoubleIntegrator::nominal();
    let dt = 1e-4;
    let cfg = SimConfig {
        early_stop: false,
        ..config(dt, 10.0)
    };
    let radius = 1e-2;
    let tolerance = 1e-3;
    let starts: [[f64; 2]; 10] = [
        [2.0, 0.0],
        [0.0, 2.0],
        [-1.0, 1.5],
        [3.0, -1.0],
        [-2.0, 0.0],
        [0.0, -2.0],
        [1.0, -1.5],
        [-3.0, 1.0],
        [4.0, 2.0],
        [-0.5, -2.5],
    ];
    let mut above = 0;
    let mut below = 0;
    for [q1, q2] in starts {
        if q1 + 0.5 * q2 * q2.abs() > 0.0 {
            above += 1;
        } else {
            below += 1;
        }
        let (run, trajectory) = recorded(&plant, &law, &cfg, [q1, q2]);
        let arrival = minimum_time(q1, q2);
        let expected = arrival - time_to_go_at_radius(radius);
        let entry = first_entry(&trajectory, radius).expect("the law reaches the origin");
        let error = entry - expected;
        eprintln!(
            "min-time ({q1:5.2}, {q2:5.2}): T = {arrival:.5} s, entry at r = {radius}: \
             simulated {entry:.5} s, closed form {expected:.5} s, error {:+.3} ms",
            error * 1e3
        );
        assert!(
            error.abs() < tolerance,
            "({q1}, {q2}): first entry {entry} s, closed form {expected} s"
        );
        // The bang–bang law applies full force, and the motion settles (stays inside 1e-2 to
        // the horizon).
        assert_eq!(run.peak_applied, 1.0);
        assert!(matches!(run.outcome, Outcome::Settled { .. }), "{run:?}");
    }
    assert!(
        above >= 4 && below >= 4,
        "both sides of the switching curve"
    );
}

// ---------------------------------------------------------------------------------------------
// Trap door.
// ---------------------------------------------------------------------------------------------

/// With the unit saturation inactive, the trap door (14)-(19) puts the nominal plant exactly at
/// rest at the origin at `t_f = (π/2)√7`, and the restarted law holds it there.
#[test]
fn trap_door_parks_the_unsaturated_plant_at_the_origin_at_tf() {
    let law = build(ControllerId::TrapDoor, &[]);
    let plant = DoubleIntegrator::nominal();
    let tf = FRAC_PI_2 * 7f64.sqrt();
    for start in [
        [0.6, 0.0],
        [0.0, 0.5],
        [-0.5, 0.3],
        [0.4, -0.45],
        [-0.3, -0.3],
    ] {
        // Horizon exactly t_f: the last recorded sample is the state at t_f.
        let exact_horizon = SimConfig {
            early_stop: false,
            ..config(1e-3, tf)
        };
        let (_, trajectory) = recorded(&plant, &law, &exact_horizon, start);
        let peak = trajectory
            .command
            .iter()
            .fold(0.0_f64, |m, u| m.max(u.abs()));
        assert!(
            peak <= 1.0,
            "{start:?}: |u| reaches {peak}, the saturation acts"
        );
        let last = trajectory.len() - 1;
        assert!((trajectory.t[last] - tf).abs() < 1e-12);
        let [q1, q2] = trajectory.body[last];
        eprintln!("trap door {start:?}: state at t_f = ({q1:.3e}, {q2:.3e})");
        assert!(
            q1.abs() < 1e-6 && q2.abs() < 1e-6,
            "{start:?}: ({q1}, {q2}) at t_f"
        );
        // Halfway the body is well away from the origin: the test is not passing trivially.
        assert!(norm(trajectory.body[last / 2]) > 0.05);

        // Afterwards: three more cycles, restarted with xc = (q1, 0) ≈ 0.
        let long = SimConfig {
            early_stop: false,
            ..config(1e-3, 4.0 * tf)
        };
        let (run, trajectory) = recorded(&plant, &law, &long, start);
        for (i, &t) in trajectory.t.iter().enumerate() {
            if t >= tf {
                let [q1, q2] = trajectory.body[i];
                assert!(
                    q1.abs() < 1e-6 && q2.abs() < 1e-6,
                    "{start:?}: ({q1}, {q2}) at t = {t}"
                );
                assert!(trajectory.command[i].abs() < 1e-5, "t = {t}");
            }
        }
        assert!(matches!(run.outcome, Outcome::Settled { .. }));
    }
}

/// The open-loop minimum-energy law (9)-(10), restarted every `t_f`, on a plant heavier than
/// the law's model (`M = 1.25`, model `m = 1`), from a start small enough that the unit
/// saturation never acts.
///
/// Within a cycle the input is linear in the cycle time, `u(τ) = aτ + b` with
/// `a = 12 q10/t_f³ + 6 q20/t_f²`, `b = −(6 q10/t_f² + 4 q20/t_f)` for the held sample
/// `(q10, q20)`, so the body follows the cubic `q1 = q10 + q20 τ + (aτ³/6 + bτ²/2)/M`,
/// `q2 = q20 + (aτ²/2 + bτ)/M`. The law misses (it expected `M = 1`) and restarts from the
/// state it reaches, cycle after cycle. RK4 integrates a cubic motion exactly, and the driver
/// lands on every restart instant, so the simulation must match this closed form to rounding
/// in every cycle — whether the restart instants fall on the grid (`dt = 1e-3`) or inside a
/// step (`dt = 7e-4`).
///
/// The last RK4 stage of a cycle must see the active law at `τ = t_f` (conventions §1.2): a
/// stage evaluated one ulp past `t_f`, with the law shut off, would leave an error of
/// `h/6 · |u(t_f)|/M` in velocity per cycle, which this comparison detects.
#[test]
fn restarted_open_loop_minimum_energy_law_follows_the_cycle_closed_form() {
    let mass = 1.25;
    let plant = DoubleIntegrator::with_mass(mass).unwrap();
    let law = build(ControllerId::MinimumEnergyOpenLoop, &[]);
    let tf: f64 = law.params().get("tf");
    let start = [1.0, 0.3];
    // The closed form at the start of each cycle.
    let cycles = 6;
    let mut samples = vec![start];
    for _ in 0..cycles {
        let [q10, q20] = *samples.last().unwrap();
        let a = 12.0 * q10 / tf.powi(3) + 6.0 * q20 / tf.powi(2);
        let b = -(6.0 * q10 / tf.powi(2) + 4.0 * q20 / tf);
        samples.push([
            q10 + q20 * tf + (a * tf.powi(3) / 6.0 + b * tf * tf / 2.0) / mass,
            q20 + (a * tf * tf / 2.0 + b * tf) / mass,
        ]);
    }
    let exact = |t: f64| -> [f64; 2] {
        let j = ((t / tf) + 1e-9).floor() as usize;
        let tau = t - j as f64 * tf;
        let [q10, q20] = samples[j];
        let a = 12.0 * q10 / tf.powi(3) + 6.0 * q20 / tf.powi(2);
        let b = -(6.0 * q10 / tf.powi(2) + 4.0 * q20 / tf);
        [
            q10 + q20 * tau + (a * tau.powi(3) / 6.0 + b * tau * tau / 2.0) / mass,
            q20 + (a * tau * tau / 2.0 + b * tau) / mass,
        ]
    };
    for dt in [1e-3, 7e-4] {
        let cfg = SimConfig {
            early_stop: false,
            ..config(dt, cycles as f64 * tf)
        };
        let (run, trajectory) = recorded(&plant, &law, &cfg, start);
        assert!(run.peak_command < 1.0, "saturated: {}", run.peak_command);
        let mut worst: f64 = 0.0;
        for (i, &t) in trajectory.t.iter().enumerate() {
            let [q1, q2] = exact(t);
            let [s1, s2] = trajectory.body[i];
            worst = worst.max((s1 - q1).abs()).max((s2 - q2).abs());
        }
        eprintln!("min-energy-ol, M = {mass}, dt = {dt}: worst state error {worst:.3e}");
        assert!(worst < 1e-9, "dt = {dt}: worst state error {worst}");
    }
}

// ---------------------------------------------------------------------------------------------
// The linear PD loop: q1'' + k2 q1' + k1 q1 = 0 while |u| < 1.
// ---------------------------------------------------------------------------------------------

/// The closed-form solution of the underdamped loop `q1'' + k2 q1' + k1 q1 = 0`.
#[derive(Debug, Clone, Copy)]
struct LinearPd {
    k1: f64,
    k2: f64,
    sigma: f64,
    omega: f64,
    a: f64,
    b: f64,
}

impl LinearPd {
    fn new(k1: f64, k2: f64, start: [f64; 2]) -> Self {
        let sigma = 0.5 * k2;
        let omega = (k1 - sigma * sigma).sqrt();
        assert!(omega > 0.0, "underdamped gains only");
        LinearPd {
            k1,
            k2,
            sigma,
            omega,
            a: start[0],
            b: (start[1] + sigma * start[0]) / omega,
        }
    }

    fn state(&self, t: f64) -> [f64; 2] {
        let (s, c) = (self.omega * t).sin_cos();
        let e = (-self.sigma * t).exp();
        [
            e * (self.a * c + self.b * s),
            e * ((self.b * self.omega - self.sigma * self.a) * c
                - (self.a * self.omega + self.sigma * self.b) * s),
        ]
    }

    fn command(&self, t: f64) -> f64 {
        let [q1, q2] = self.state(t);
        -self.k1 * q1 - self.k2 * q2
    }

    fn radius(&self, t: f64) -> f64 {
        norm(self.state(t))
    }

    /// d|q|/dt = q·q'/|q|
    fn radius_rate(&self, t: f64) -> f64 {
        let [q1, q2] = self.state(t);
        (q1 * q2 + q2 * self.command(t)) / norm([q1, q2])
    }

    /// A time after which `|q(t)| < r` certainly: `|q1|, |q2| ≤ e^{−σt} √(a²+b²)·(1, √(σ²+ω²))`.
    fn certainly_inside_after(&self, r: f64) -> f64 {
        let amplitude = self.a.hypot(self.b);
        let bound = amplitude * (1.0 + self.sigma * self.sigma + self.omega * self.omega).sqrt();
        (bound / r).ln().max(0.0) / self.sigma
    }

    /// The last inward crossing of the circle of radius `r`: scan backwards from a time after
    /// which the state is certainly inside, then bisect the bracketing interval.
    ///
    /// Panics if the crossing is not clean — a nearly tangent crossing, or a later local
    /// maximum of the norm so close to `r` that the scan could have stepped over an excursion
    /// outside: then `r` is a bad choice for this start.
    fn last_crossing(&self, r: f64) -> f64 {
        let step = 1e-4;
        let mut t = self.certainly_inside_after(r);
        // Largest possible |d|q|/dt| near the circle: |q'| ≤ |A| |q| with |A| the Frobenius
        // norm of [[0, 1], [−k1, −k2]].
        let speed = (1.0 + self.k1 * self.k1 + self.k2 * self.k2).sqrt() * r;
        while self.radius(t) < r {
            // Within one scan step of the circle the norm must be on its way in (the clean
            // crossing ahead of us); a norm this close to r that is not falling steeply is a
            // local maximum that could hide an excursion between two scan points.
            assert!(
                self.radius(t) < r - speed * step || self.radius_rate(t) < -0.1 * r,
                "r = {r}: the norm grazes the circle at t = {t}"
            );
            t -= step;
            assert!(t > 0.0, "the start is inside the circle");
        }
        let (mut lo, mut hi) = (t, t + step);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.radius(mid) >= r {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let crossing = 0.5 * (lo + hi);
        assert!(
            self.radius_rate(crossing) < -0.1 * r,
            "r = {r}: the crossing at {crossing} is nearly tangent"
        );
        crossing
    }
}

/// State error at t = 5 s of RK4 on the linear PD loop for a step `dt`.
fn pd_error_at_5s(k1: f64, k2: f64, start: [f64; 2], dt: f64) -> f64 {
    let law = build(ControllerId::Pd, &[("k1", k1), ("k2", k2)]);
    let cfg = SimConfig {
        early_stop: false,
        ..config(dt, 5.0)
    };
    let mut recorder = TrajectoryRecorder::new(u64::MAX, 2);
    let run = Runner::condition(&Condition::nominal(), &law, &cfg).record(start, &mut recorder);
    assert!(
        run.peak_command < 1.0,
        "|u| = {} saturates: the loop is not linear",
        run.peak_command
    );
    let trajectory = recorder.finish();
    let last = trajectory.len() - 1;
    assert_eq!(trajectory.t[last], 5.0);
    let exact = LinearPd::new(k1, k2, start).state(5.0);
    let [q1, q2] = trajectory.body[last];
    (q1 - exact[0]).hypot(q2 - exact[1])
}

/// Classical RK4 is fourth order: halving the step divides the error by 2⁴ = 16.
#[test]
fn rk4_error_falls_sixteenfold_per_halving() {
    for (k1, k2, start) in [
        (1.0, 1.25, [0.4, 0.3]),
        (4.0, 0.8, [0.15, -0.2]),
        (2.0, 0.5, [-0.3, 0.3]),
    ] {
        let errors: Vec<f64> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|&dt| pd_error_at_5s(k1, k2, start, dt))
            .collect();
        let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
        eprintln!(
            "RK4 k1 = {k1}, k2 = {k2}: errors {:.3e} {:.3e} {:.3e}, ratios {:.3} {:.3}",
            errors[0], errors[1], errors[2], ratios[0], ratios[1]
        );
        for ratio in ratios {
            assert!((14.0..=18.0).contains(&ratio), "ratio {ratio}: {errors:?}");
        }
    }
}

/// The AST of the linear PD loop — the last inward crossing, interpolated linearly between
/// grid points — matches the analytic last crossing of the closed-form norm.
///
/// The lightly damped case (k1 = 4, k2 = 0.4) has a norm that swings by a factor ~2 each half
/// period (|q2| peaks at ≈ 2|q1|), so it enters and leaves the circle several times before it
/// stays: the test tells the last inward crossing from the first.
#[test]
fn settling_time_matches_the_analytic_last_crossing() {
    let mut multiple_crossings = 0;
    for (k1, k2, start, radius) in [
        (1.0, 1.25, [0.5, 0.0], 0.01),
        (1.0, 1.25, [0.5, 0.0], 0.02),
        (1.0, 1.25, [-0.3, 0.4], 0.01),
        (1.0, 1.25, [0.2, -0.6], 0.005),
        (4.0, 0.4, [0.2, 0.0], 0.01),
        (4.0, 0.4, [-0.1, 0.3], 0.02),
    ] {
        let exact = LinearPd::new(k1, k2, start);
        let analytic = exact.last_crossing(radius);
        let first_inside = (0..)
            .map(|i| i as f64 * 1e-4)
            .find(|&t| exact.radius(t) <= radius)
            .unwrap();
        if analytic - first_inside > 0.1 {
            multiple_crossings += 1;
        }
        let law = build(ControllerId::Pd, &[("k1", k1), ("k2", k2)]);
        let cfg = SimConfig {
            settle_radius: radius,
            ..config(1e-3, 60.0)
        };
        let run = Runner::condition(&Condition::nominal(), &law, &cfg).run(start);
        assert!(run.peak_command < 1.0, "saturated: {}", run.peak_command);
        let ast = run.ast().expect("settles");
        eprintln!(
            "PD k1 = {k1}, k2 = {k2}, {start:?}, r = {radius}: AST {ast:.9} s, analytic \
             {analytic:.9} s (first entry {first_inside:.3} s), error {:.2e} s",
            ast - analytic
        );
        assert!(
            (ast - analytic).abs() < 1e-6,
            "AST {ast} vs analytic {analytic}"
        );
    }
    assert!(multiple_crossings >= 1, "no case re-enters the circle");
}

/// Composite Simpson rule with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    assert_eq!(n % 2, 0, "Simpson needs an even number of intervals");
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += weight * f(a + i as f64 * h);
    }
    sum * h / 3.0
}

/// In the linear region the energy `∫₀^AST u² dt` equals the quadrature of the closed form.
#[test]
fn pd_energy_matches_the_closed_form_integral() {
    for (k1, k2, start) in [
        (1.0, 1.25, [0.5, 0.0]),
        (1.0, 1.25, [-0.3, 0.4]),
        (1.0, 1.25, [0.2, -0.6]),
        (4.0, 0.4, [0.2, 0.0]),
    ] {
        let exact = LinearPd::new(k1, k2, start);
        let law = build(ControllerId::Pd, &[("k1", k1), ("k2", k2)]);
        let run = Runner::condition(&Condition::nominal(), &law, &config(1e-3, 60.0)).run(start);
        assert!(run.peak_command < 1.0, "saturated: {}", run.peak_command);
        let ast = run.ast().expect("settles");
        let energy = run.energy.expect("a settled run has an energy");
        let closed_form = simpson(|t| exact.command(t).powi(2), 0.0, ast, 200_000);
        let relative = (energy - closed_form).abs() / closed_form;
        eprintln!(
            "PD energy k1 = {k1}, k2 = {k2}, {start:?}: simulated {energy:.10}, closed form {closed_form:.10}, \
             relative {relative:.2e}"
        );
        assert!(relative < 1e-6, "{energy} vs {closed_form}");
    }
}

// ---------------------------------------------------------------------------------------------
// Divergence.
// ---------------------------------------------------------------------------------------------

/// On the plant `1/(s − 2)²` no input with |u| ≤ 1 can hold the radius-5 starts.
///
/// With `a = −2` the plant is `q1'' = u + 4 q1' − 4 q1`. For `z = q2 − 2 q1`,
/// `z' = 2 z + u`, so once `|z| > 1/2` it grows at least like `(|z0| − ½) e^{2t}`, whatever the
/// law. All 20 starts have `|z0| ≥ 1.6`, and since `|z| ≤ √5 |q|`, the state leaves the
/// divergence ball `|q| ≤ 1e6` before `t* = ½ ln((√5·1e6 + ½)/(|z0| − ½))` (about 7.3 s).
/// Every controller must report that as `Diverged` at a finite time before `t*`, never panic
/// and never hang.
#[test]
fn runaway_plant_is_reported_as_diverged() {
    let plant = DoubleIntegrator::real_poles(-2.0).unwrap();
    let cfg = config(1e-3, 30.0);
    for &id in ControllerId::ALL {
        let law = id.build_nominal().unwrap();
        for start in initial_conditions().map(|p| p.first_two()) {
            let z0 = start[1] - 2.0 * start[0];
            assert!(z0.abs() > 1.5);
            let bound = 0.5 * ((5f64.sqrt() * cfg.divergence_norm + 0.5) / (z0.abs() - 0.5)).ln();
            let run =
                Runner::condition(&Condition::on(PlantModel::Rigid(plant)), &law, &cfg).run(start);
            match run.outcome {
                Outcome::Diverged { at } => {
                    assert!(at.is_finite() && at > 0.0, "{id} {start:?}: at {at}");
                    assert!(at <= bound + cfg.dt, "{id} {start:?}: at {at} > {bound}");
                    assert_eq!(run.end_time, at);
                }
                other => panic!("{id} {start:?}: {other:?} on a plant no |u| ≤ 1 can hold"),
            }
            assert_eq!(run.energy, None);
            assert!(run.peak_applied <= 1.0);
        }
    }
    // PD in particular: the run stops near where the analysis says.
    let run = Runner::condition(
        &Condition::on(PlantModel::Rigid(plant)),
        &ControllerId::Pd.build_nominal().unwrap(),
        &cfg,
    )
    .run([5.0, 0.0]);
    eprintln!("PD on 1/(s-2)^2 from (5, 0): {}", run.outcome);
}

// ---------------------------------------------------------------------------------------------
// Early stop.
// ---------------------------------------------------------------------------------------------

/// The proof the early-stop rule of `SimConfig::early_stop` relies on: every nominal run gives
/// bit-for-bit the same outcome and energy with and without the rule.
#[test]
fn early_stop_gives_the_full_horizon_ast() {
    let plant = DoubleIntegrator::nominal();
    let early = SimConfig::default();
    assert!(early.early_stop);
    let full = SimConfig {
        early_stop: false,
        ..early
    };
    let jobs: Vec<(ControllerId, [f64; 2])> = ControllerId::ALL
        .iter()
        .flat_map(|&id| initial_conditions().map(|ic| (id, ic.first_two())))
        .collect();
    // Both cores: 260 full-horizon runs.
    let results: Vec<(ControllerId, [f64; 2], RunResult, RunResult)> = std::thread::scope(|s| {
        let half = jobs.len() / 2;
        let handles: Vec<_> = [&jobs[..half], &jobs[half..]]
            .into_iter()
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(id, ic)| {
                            let law = id.build_nominal().unwrap();
                            let condition = Condition::on(PlantModel::Rigid(plant));
                            let a = Runner::condition(&condition, &law, &early).run(ic);
                            let b = Runner::condition(&condition, &law, &full).run(ic);
                            (id, ic, a, b)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let mut stopped_early = 0;
    for (id, ic, a, b) in &results {
        assert_eq!(
            outcome_bits(&a.outcome),
            outcome_bits(&b.outcome),
            "{id} {ic:?}: {} with early stop, {} without",
            a.outcome,
            b.outcome
        );
        assert_eq!(
            a.energy.map(f64::to_bits),
            b.energy.map(f64::to_bits),
            "{id} {ic:?}: energy {:?} vs {:?}",
            a.energy,
            b.energy
        );
        assert_eq!(b.end_time, full.horizon);
        if a.end_time < full.horizon {
            stopped_early += 1;
        }
    }
    // The rule is exercised: most settled runs stop well before the horizon.
    eprintln!(
        "early stop: {stopped_early} of {} runs stopped early",
        results.len()
    );
    assert!(
        stopped_early > 100,
        "only {stopped_early} runs stopped early"
    );
}

/// The bits of an outcome (variant and times), so equality is exact even for signed zeros.
fn outcome_bits(outcome: &Outcome) -> (u8, Option<u64>) {
    match *outcome {
        Outcome::Settled { at } => (0, Some(at.to_bits())),
        Outcome::NotSettled { late_entry } => (1, late_entry.map(f64::to_bits)),
        Outcome::Diverged { at } => (2, Some(at.to_bits())),
    }
}

/// Ten saturated PD runs advanced side by side end on the bits of a plain RK4 loop written
/// here, one run at a time with the same operations in the same order (the grid `t_n = n·dt`,
/// `x + (h/2)·k`, `x + (h/6)·(k1 + 2(k2 + k3) + k4)`): holding a batch's states component by
/// component changes no value.
#[test]
fn a_batch_ends_on_the_bits_of_a_plain_rk4_loop() {
    use naive_control::control::Pd;
    use naive_control::sim::{simulate_lanes, Environment, NoObserver};
    let (k1, k2) = (1.0, 1.6);
    let law = Pd { k1, k2 };
    let cfg = SimConfig {
        early_stop: false,
        ..config(0.01, 25.0)
    };
    let initial: [[f64; 2]; 10] = std::array::from_fn(|i| initial_conditions()[i].first_two());
    let runs = simulate_lanes(
        &DoubleIntegrator::nominal(),
        &law,
        &cfg,
        &Environment::NOMINAL,
        initial.map(Into::into),
        std::array::from_fn(|i| i as u64),
        &mut NoObserver,
    );
    let rate = |x: [f64; 2]| {
        let u = (-k1 * x[0] - k2 * x[1]).clamp(-1.0, 1.0);
        [x[1], u * 1.0]
    };
    let steps = (cfg.horizon / cfg.dt).round() as u64;
    for (run, start) in runs.iter().zip(initial) {
        let mut x = start;
        for n in 0..steps {
            let t = n as f64 * cfg.dt;
            let t_next = if n + 1 == steps {
                cfg.horizon
            } else {
                (n + 1) as f64 * cfg.dt
            };
            let h = t_next - t;
            let half = 0.5 * h;
            let at = |k: [f64; 2], h: f64| [x[0] + h * k[0], x[1] + h * k[1]];
            let r1 = rate(x);
            let r2 = rate(at(r1, half));
            let r3 = rate(at(r2, half));
            let r4 = rate(at(r3, h));
            let sixth = h / 6.0;
            for i in 0..2 {
                x[i] += sixth * (r1[i] + 2.0 * (r2[i] + r3[i]) + r4[i]);
            }
        }
        assert_eq!(run.steps, steps, "from {start:?}");
        assert_eq!(
            run.final_body.map(f64::to_bits),
            x.map(f64::to_bits),
            "from {start:?}: {:?} against {x:?}",
            run.final_body
        );
        assert!(
            run.peak_command > 1.0,
            "from {start:?}: the input never saturates"
        );
    }
}
