//! The `[initial_conditions]` table of a study file: the plant's initial states, each of the
//! plant's dimension (2 on the paper's plants, `n` for a `[plant]` of `n` states), in one of
//! four forms:
//!
//! ```toml
//! points = [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0]]                 # each state given
//! circle = { radius = 5.0, count = 20, plane = [0, 1] }          # a circle in a plane of two states
//! grid = { states = [0, 2], lo = [-2, -1], hi = [2, 1], count = [5, 3] }   # a grid over states
//! box = { lo = [-1, -1, -1], hi = [1, 1, 1], count = 50, seed = 7 }        # a Latin hypercube
//! ```
//!
//! (and, on the paper's plane, `grid = { q1 = [lo, hi, n], q2 = [lo, hi, n] }`). The states a
//! form does not name start at zero, and so do the controllers' own states.
//!
//! A box is sampled by the Monte Carlo's own Latin hypercube ([`LatinHypercube`]), written
//! by hand on the project's seeded ChaCha8 streams rather than taken from a crate: its points
//! are a function of the seed alone, the same on every machine and in every later version,
//! which a sampler with its own generator and order of draws would not promise.

use super::walk::{Field, Walked};
use super::MAX_INITIAL_CONDITIONS;
use crate::experiment::circle;
use crate::params::format_number;
use crate::robustness::montecarlo::LatinHypercube;

/// The initial states of the table at `field`, each of `dimension` numbers, with the field
/// that gave each one (for a later refusal to point at).
pub(super) fn read<'n>(field: &Field<'n>, dimension: usize) -> Walked<Vec<(Vec<f64>, Field<'n>)>> {
    let table = field.table(&["circle", "points", "grid", "box"])?;
    let given: Vec<_> = table.entries().to_vec();
    let [(kind, shape)] = given.as_slice() else {
        return Err(field.error(
            "give exactly one of circle = { radius, count }, points = [[x1, …, xn], …], \
             grid = { states, lo, hi, count } (or { q1 = [lo, hi, n], q2 = [lo, hi, n] }) or \
             box = { lo, hi, count, seed }",
        ));
    };
    match *kind {
        "circle" => circle_of(shape, dimension),
        "points" => points_of(shape, dimension),
        "grid" => grid_of(shape, dimension),
        _ => box_of(shape, dimension),
    }
}

/// A count of points, 1 to [`MAX_INITIAL_CONDITIONS`].
fn count(field: &Field<'_>) -> Walked<usize> {
    Ok(field.integer_in(1, MAX_INITIAL_CONDITIONS as i64)? as usize)
}

/// A state index below `dimension`.
fn state_index(field: &Field<'_>, dimension: usize) -> Walked<usize> {
    let index = field.integer_in(0, i64::MAX)?;
    if index as u64 >= dimension as u64 {
        return Err(field.error(format!(
            "state {index} is out of range: the plant has {dimension} states, 0 to {}",
            dimension - 1
        )));
    }
    Ok(index as usize)
}

/// Distinct state indices below `dimension`, `what` naming them for a repeat.
fn state_indices(field: &Field<'_>, dimension: usize, what: &str) -> Walked<Vec<usize>> {
    let items = field.items()?;
    let mut indices: Vec<usize> = Vec::with_capacity(items.len());
    for item in &items {
        let index = state_index(item, dimension)?;
        if indices.contains(&index) {
            return Err(item.error(format!("state {index} is named twice in {what}")));
        }
        indices.push(index);
    }
    Ok(indices)
}

/// `numbers`, one per state: `dimension` of them.
fn state_numbers(field: &Field<'_>, dimension: usize, what: &str) -> Walked<Vec<f64>> {
    let numbers = field.numbers()?;
    if numbers.len() != dimension {
        return Err(field.error(format!(
            "expected {dimension} numbers ({what}), found {}",
            numbers.len()
        )));
    }
    Ok(numbers)
}

/// The plural of states, for a message.
fn states(n: usize) -> String {
    format!("{n} state{}", if n == 1 { "" } else { "s" })
}

fn circle_of<'n>(shape: &Field<'n>, dimension: usize) -> Walked<Vec<(Vec<f64>, Field<'n>)>> {
    let table = shape.table(&["radius", "count", "plane"])?;
    let radius_field = table.require("radius")?;
    let radius = radius_field.positive()?;
    let count = count(&table.require("count")?)?;
    let (i, j) = match table.get("plane") {
        Some(plane) => {
            let items = plane.items()?;
            if items.len() != 2 {
                return Err(plane.error(format!(
                    "expected the plane's 2 state indices [i, j], found {}",
                    items.len()
                )));
            }
            let indices = state_indices(&plane, dimension, "the plane")?;
            (indices[0], indices[1])
        }
        None if dimension < 2 => {
            return Err(shape.error(format!(
                "a circle lies in a plane of two states, and the plant has {}: give points, a \
                 grid or a box",
                states(dimension)
            )))
        }
        None => (0, 1),
    };
    Ok(circle(radius, count)
        .into_iter()
        .map(|[a, b]| {
            let mut x = vec![0.0; dimension];
            x[i] = a;
            x[j] = b;
            (x, radius_field.clone())
        })
        .collect())
}

fn points_of<'n>(shape: &Field<'n>, dimension: usize) -> Walked<Vec<(Vec<f64>, Field<'n>)>> {
    let items = shape.items()?;
    if items.is_empty() || items.len() > MAX_INITIAL_CONDITIONS {
        return Err(shape.error(format!(
            "expected 1 to {MAX_INITIAL_CONDITIONS} points, found {}",
            items.len()
        )));
    }
    items
        .into_iter()
        .map(|item| {
            let what = format!("one per state of the plant's {}", states(dimension));
            let x = state_numbers(&item, dimension, &what)?;
            Ok((x.into_iter().map(|v| v + 0.0).collect(), item))
        })
        .collect()
}

/// `n` values evenly spaced from `lo` to `hi` (`lo` alone for one).
fn spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if n == 1 {
                lo
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

fn grid_of<'n>(shape: &Field<'n>, dimension: usize) -> Walked<Vec<(Vec<f64>, Field<'n>)>> {
    let table = shape.table(&["q1", "q2", "states", "lo", "hi", "count"])?;
    let axes: Vec<(usize, Vec<f64>)> = if table.get("states").is_none()
        && table
            .entries()
            .iter()
            .any(|(k, _)| matches!(*k, "q1" | "q2"))
    {
        paper_plane_axes(&table, dimension)?
    } else {
        if let Some((key, field)) = table
            .entries()
            .iter()
            .find(|(k, _)| matches!(*k, "q1" | "q2"))
        {
            return Err(field.error(format!(
                "'{key}' belongs to the grid of the paper's plane, {{ q1 = [lo, hi, n], q2 = \
                 [lo, hi, n] }}: with states, give lo, hi and count per state"
            )));
        }
        let states_field = table.require("states")?;
        let indices = state_indices(&states_field, dimension, "the grid's states")?;
        if indices.is_empty() {
            return Err(states_field.error("a grid needs at least one state"));
        }
        let k = indices.len();
        let per_state = |key: &str| -> Walked<(Field<'n>, Vec<f64>)> {
            let field = table.require(key)?;
            let values = field.numbers()?;
            if values.len() != k {
                return Err(field.error(format!(
                    "expected {k} numbers, one per state of states, found {}",
                    values.len()
                )));
            }
            Ok((field, values))
        };
        let (_, lo) = per_state("lo")?;
        let (hi_field, hi) = per_state("hi")?;
        let count_field = table.require("count")?;
        let counts = count_field.items()?;
        if counts.len() != k {
            return Err(count_field.error(format!(
                "expected {k} counts, one per state of states, found {}",
                counts.len()
            )));
        }
        let mut axes = Vec::with_capacity(k);
        for (s, &index) in indices.iter().enumerate() {
            if lo[s] > hi[s] {
                return Err(hi_field.error(format!(
                    "state {index}: lo = {} is above hi = {}",
                    format_number(lo[s]),
                    format_number(hi[s])
                )));
            }
            let n = count(&counts[s])?;
            if n == 1 && lo[s] != hi[s] {
                return Err(counts[s].error(format!("state {index}: one point needs lo = hi")));
            }
            axes.push((index, spaced(lo[s], hi[s], n)));
        }
        axes
    };
    let total = axes
        .iter()
        .try_fold(1usize, |total, (_, values)| total.checked_mul(values.len()))
        .filter(|&total| total <= MAX_INITIAL_CONDITIONS);
    let Some(total) = total else {
        let sizes: Vec<String> = axes.iter().map(|(_, v)| v.len().to_string()).collect();
        return Err(shape.error(format!(
            "{} points is more than {MAX_INITIAL_CONDITIONS}",
            sizes.join(" × ")
        )));
    };
    // Full factorial, the first state varying slowest.
    Ok((0..total)
        .map(|point| {
            let mut x = vec![0.0; dimension];
            let mut rest = point;
            for (index, values) in axes.iter().rev() {
                x[*index] = values[rest % values.len()] + 0.0;
                rest /= values.len();
            }
            (x, shape.clone())
        })
        .collect())
}

/// The axes of `grid = { q1 = [lo, hi, n], q2 = [lo, hi, n] }`: states 0 and 1.
fn paper_plane_axes(
    table: &super::walk::Table<'_>,
    dimension: usize,
) -> Walked<Vec<(usize, Vec<f64>)>> {
    if dimension < 2 {
        return Err(table.field().error(format!(
            "a grid of q1 and q2 needs two states, and the plant has {}: give \
             grid = {{ states = [0], lo = [..], hi = [..], count = [..] }}",
            states(dimension)
        )));
    }
    let axis = |key: &str| -> Walked<Vec<f64>> {
        let field = table.require(key)?;
        let v = field.numbers_of(3)?;
        let n = v[2];
        if !(n >= 1.0 && n.fract() == 0.0 && n <= MAX_INITIAL_CONDITIONS as f64) {
            return Err(field.error(format!(
                "the count {} must be an integer from 1 to {MAX_INITIAL_CONDITIONS}",
                format_number(n)
            )));
        }
        let n = n as usize;
        if n == 1 && v[0] != v[1] {
            return Err(field.error("one point needs lo = hi"));
        }
        Ok(spaced(v[0], v[1], n))
    };
    Ok(vec![(0, axis("q1")?), (1, axis("q2")?)])
}

fn box_of<'n>(shape: &Field<'n>, dimension: usize) -> Walked<Vec<(Vec<f64>, Field<'n>)>> {
    let table = shape.table(&["lo", "hi", "count", "seed"])?;
    let what = format!("one per state of the plant's {}", states(dimension));
    let lo = state_numbers(&table.require("lo")?, dimension, &what)?;
    let hi_field = table.require("hi")?;
    let hi = state_numbers(&hi_field, dimension, &what)?;
    if let Some(d) = (0..dimension).find(|&d| lo[d] > hi[d]) {
        return Err(hi_field.error(format!(
            "state {d}: lo = {} is above hi = {}",
            format_number(lo[d]),
            format_number(hi[d])
        )));
    }
    let count = count(&table.require("count")?)?;
    let seed = match table.get("seed") {
        Some(seed) => seed.integer_in(0, i64::MAX)? as u64,
        None => 0,
    };
    Ok(latin_hypercube(&lo, &hi, count, seed)
        .into_iter()
        .map(|x| (x, shape.clone()))
        .collect())
}

/// `count` points of the box `[lo, hi]` (`lo ≤ hi` state by state): along each state, each of
/// the `count` equal strata holds one point (a state with `lo = hi` is that value at every
/// point).
fn latin_hypercube(lo: &[f64], hi: &[f64], count: usize, seed: u64) -> Vec<Vec<f64>> {
    let cube = LatinHypercube::new(count as u64, lo.len(), seed);
    (0..count as u64)
        .map(|k| {
            let unit = cube.point(k);
            (0..lo.len())
                // below 1 in the cube; a rounding up past hi is held at hi
                .map(|d| (lo[d] + (hi[d] - lo[d]) * unit[d]).min(hi[d]) + 0.0)
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::node;
    use super::*;

    /// The points of `[initial_conditions]` written as `text`, for a plant of `dimension`
    /// states, or the refusal as `key: reason`.
    fn points(text: &str, dimension: usize) -> Result<Vec<Vec<f64>>, String> {
        let text = format!("[initial_conditions]\n{text}\n");
        let root = node::parse(&text).unwrap();
        let root = Field::root(&root);
        let field = root
            .open_table()
            .unwrap()
            .get("initial_conditions")
            .unwrap();
        read(&field, dimension)
            .map(|points| points.into_iter().map(|(p, _)| p).collect())
            .map_err(|e| format!("{}: {}", e.key, e.reason))
    }

    #[test]
    fn points_give_every_state_and_must_have_the_plants_dimension() {
        assert_eq!(
            points("points = [[1, 2, 3], [-0.0, 0, 5]]", 3).unwrap(),
            [[1.0, 2.0, 3.0], [0.0, 0.0, 5.0]]
        );
        let short = points("points = [[1, 2, 3], [1, 2]]", 3).unwrap_err();
        assert!(
            short.starts_with("initial_conditions.points[1]: expected 3 numbers")
                && short.contains("found 2"),
            "{short}"
        );
        assert!(points("points = []", 2).is_err());
    }

    #[test]
    fn a_circle_lies_in_its_plane_with_the_other_states_zero() {
        let paper = points("circle = { radius = 5.0, count = 20 }", 2).unwrap();
        let expected: Vec<Vec<f64>> = circle(5.0, 20).iter().map(|p| p.to_vec()).collect();
        assert_eq!(paper, expected);
        let plane = points("circle = { radius = 2.0, count = 4, plane = [3, 1] }", 4).unwrap();
        for (point, [a, b]) in plane.iter().zip(circle(2.0, 4)) {
            assert_eq!(point, &vec![0.0, b, 0.0, a]);
        }
        let outside = points("circle = { radius = 2.0, count = 4, plane = [0, 4] }", 4);
        assert!(
            outside
                .as_ref()
                .unwrap_err()
                .starts_with("initial_conditions.circle.plane[1]: state 4 is out of range: the plant has 4 states"),
            "{outside:?}"
        );
        assert!(
            points("circle = { radius = 2.0, count = 4, plane = [1, 1] }", 4)
                .unwrap_err()
                .contains("named twice")
        );
        assert!(points("circle = { radius = 2.0, count = 4, plane = [1] }", 4).is_err());
        assert!(points("circle = { radius = 2.0, count = 4 }", 1)
            .unwrap_err()
            .contains("plant has 1 state"));
    }

    #[test]
    fn a_grid_over_named_states_is_full_factorial_the_first_slowest() {
        let grid = points(
            "grid = { states = [2, 0], lo = [-1, 10], hi = [1, 10], count = [3, 1] }",
            3,
        )
        .unwrap();
        assert_eq!(
            grid,
            [[10.0, 0.0, -1.0], [10.0, 0.0, 0.0], [10.0, 0.0, 1.0]]
        );
        let square = points(
            "grid = { states = [0, 1], lo = [0, 0], hi = [1, 2], count = [2, 3] }",
            2,
        )
        .unwrap();
        assert_eq!(
            square,
            [
                [0.0, 0.0],
                [0.0, 1.0],
                [0.0, 2.0],
                [1.0, 0.0],
                [1.0, 1.0],
                [1.0, 2.0]
            ]
        );
        // the paper's form is the grid over states 0 and 1
        let paper = points("grid = { q1 = [0, 1, 2], q2 = [0, 2, 3] }", 2).unwrap();
        assert_eq!(paper, square);
        let refused = |text: &str, dimension: usize| points(text, dimension).unwrap_err();
        let reversed = refused(
            "grid = { states = [0, 1], lo = [0, 1], hi = [1, 0], count = [2, 2] }",
            2,
        );
        assert!(
            reversed.starts_with("initial_conditions.grid.hi: state 1: lo = 1 is above hi = 0"),
            "{reversed}"
        );
        assert!(refused(
            "grid = { states = [0, 5], lo = [0, 0], hi = [1, 1], count = [2, 2] }",
            3
        )
        .starts_with("initial_conditions.grid.states[1]: state 5 is out of range"));
        assert!(refused(
            "grid = { states = [0, 1], lo = [0], hi = [1, 1], count = [2, 2] }",
            2
        )
        .starts_with("initial_conditions.grid.lo: expected 2 numbers"));
        assert!(refused(
            "grid = { states = [0, 1], lo = [0, 0], hi = [1, 1], count = [200, 200] }",
            2
        )
        .contains("200 × 200 points is more than 10000"));
        assert!(refused(
            "grid = { states = [0], q1 = [0, 1, 2], lo = [0], hi = [1], count = [2] }",
            2
        )
        .starts_with("initial_conditions.grid.q1:"));
        assert!(refused("grid = { q1 = [0, 1, 2], q2 = [0, 1, 2] }", 1).contains("two states"));
    }

    #[test]
    fn a_box_is_a_seeded_latin_hypercube_of_the_whole_state() {
        let text = "box = { lo = [-1, -2, 0], hi = [1, 2, 0], count = 10, seed = 4 }";
        let sampled = points(text, 3).unwrap();
        assert_eq!(
            sampled,
            latin_hypercube(&[-1.0, -2.0, 0.0], &[1.0, 2.0, 0.0], 10, 4)
        );
        assert_eq!(sampled, points(text, 3).unwrap());
        let unseeded = points("box = { lo = [-1, -2, 0], hi = [1, 2, 0], count = 10 }", 3);
        assert_eq!(
            unseeded.unwrap(),
            latin_hypercube(&[-1.0, -2.0, 0.0], &[1.0, 2.0, 0.0], 10, 0)
        );
        let reversed = points("box = { lo = [0, 3], hi = [1, 2], count = 5 }", 2).unwrap_err();
        assert!(
            reversed.starts_with("initial_conditions.box.hi: state 1: lo = 3 is above hi = 2"),
            "{reversed}"
        );
        assert!(points("box = { lo = [0, 0], hi = [1, 1], count = 5 }", 3)
            .unwrap_err()
            .starts_with("initial_conditions.box.lo: expected 3 numbers"));
        assert!(points("box = { lo = [0], hi = [1], count = 0 }", 1).is_err());
    }

    #[test]
    fn a_boxs_strata_are_each_hit_once_along_every_state() {
        let lo = [-5.0, 0.0, 2.0, -1.0];
        let hi = [5.0, 1.0, 2.0, 3.0];
        for count in [1, 2, 7, 100, 1000] {
            let points = latin_hypercube(&lo, &hi, count, 42);
            assert_eq!(points.len(), count);
            for d in 0..lo.len() {
                if lo[d] == hi[d] {
                    assert!(points.iter().all(|p| p[d] == lo[d]));
                    continue;
                }
                let mut hits = vec![0; count];
                for p in &points {
                    assert!((lo[d]..=hi[d]).contains(&p[d]), "{} outside", p[d]);
                    let stratum = ((p[d] - lo[d]) / (hi[d] - lo[d]) * count as f64) as usize;
                    hits[stratum.min(count - 1)] += 1;
                }
                assert!(hits.iter().all(|&h| h == 1), "count {count}, state {d}");
            }
        }
        // the seed decides the points, and another seed others
        assert_eq!(
            latin_hypercube(&lo, &hi, 50, 7),
            latin_hypercube(&lo, &hi, 50, 7)
        );
        assert_ne!(
            latin_hypercube(&lo, &hi, 50, 7),
            latin_hypercube(&lo, &hi, 50, 8)
        );
    }

    #[test]
    fn exactly_one_form_is_given() {
        let both =
            points("points = [[1, 2]]\ncircle = { radius = 1.0, count = 2 }", 2).unwrap_err();
        assert!(both.contains("give exactly one of"), "{both}");
    }
}
