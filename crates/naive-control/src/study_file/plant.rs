//! The `[plant]` table of a study file: a linear plant of one's own (conventions §1.10), given
//! by its matrices or its transfer function, with its name and the states settling is judged
//! on; or a plant the program registered by name (`id`, see [`crate::engine::Registry`]).
//!
//! ```toml
//! [plant]
//! name = "lagged-motor"
//! state_space = { a = [[0, 1, 0], [0, 0, 1], [0, 0, -10]], b = [[0], [0], [10]], c = [[1, 0, 0], [0, 1, 0]] }
//! settle = [0, 1]
//! ```
//!
//! ```toml
//! [plant]
//! id = "coulomb"   # registered by the program that reads the file
//! ```

use super::walk::{Field, Walked};
use crate::engine::Registry;
use crate::error::{ConfigError, Field as Blamed, Matrix, PlantPart};
use crate::plant::{
    plant_name_problem, unresolved_mode, LinearPlantMatrices, Plant, PlantModel, PlantSet,
    PlantVisitor,
};
use crate::sim::SimConfig;

/// The name of a plant whose `[plant]` table gives none.
pub const DEFAULT_PLANT_NAME: &str = "plant";

/// A `[plant]` table, read and checked.
#[derive(Debug, Clone)]
pub(super) struct PlantTable {
    /// the plant's name (`name` or `id`, or [`DEFAULT_PLANT_NAME`])
    pub name: String,
    /// the plant
    pub model: PlantModel,
    /// its number of states
    pub states: usize,
    /// its number of outputs
    pub outputs: usize,
}

const KEYS: &[&str] = &["name", "state_space", "tf", "settle"];

/// The keys of a registered plant: its name alone, since the program defines the rest.
const REGISTERED_KEYS: &[&str] = &["id"];

/// How many states a plant uses.
struct StateCount;

impl PlantVisitor for StateCount {
    type Output = usize;
    fn visit<P: Plant + 'static>(self, plant: &P) -> usize {
        plant.state_width()
    }
}

/// Read the `[plant]` table at `field`; its fastest mode must be resolved by the step of
/// `config` (conventions §1.9).
pub(super) fn read<'n>(field: &Field<'n>, config: &SimConfig) -> Walked<PlantTable> {
    if let Some(id) = field.open_table()?.get("id") {
        field.table(REGISTERED_KEYS)?;
        let name = id.string()?.trim();
        let model = Registry::installed()
            .plant(name)
            .map_err(|reason| id.error(format!("'{name}': {reason}")))?
            .clone();
        if let Some(reason) = unresolved_mode(model.fastest_rate(), config.dt) {
            return Err(id.error(reason));
        }
        return Ok(PlantTable {
            name: name.to_string(),
            states: model.visit(StateCount),
            outputs: model.output_count(),
            model,
        });
    }
    let (name, matrices) = linear(field, config)?;
    Ok(PlantTable {
        name,
        model: PlantModel::Linear(matrices.build()),
        states: matrices.order(),
        outputs: matrices.outputs(),
    })
}

/// The name and matrices of the `[plant]` table at `field` that gives them, checked.
fn linear<'n>(field: &Field<'n>, config: &SimConfig) -> Walked<(String, LinearPlantMatrices)> {
    let table = field.table(KEYS)?;
    let name = match table.get("name") {
        Some(name) => plant_name(&name)?,
        None => DEFAULT_PLANT_NAME.to_string(),
    };
    let settle_items = match table.get("settle") {
        Some(settle) => settle.items()?,
        None => Vec::new(),
    };
    let settle = settle_items
        .iter()
        .map(|i| i.integer_in(0, i64::MAX).map(|v| v as usize))
        .collect::<Walked<Vec<_>>>()?;
    // A refusal of the matrices' check, at the key that gave the part it blames.
    let blamed = |e: ConfigError, matrices: [&Field<'n>; 3], otherwise: &Field<'n>| {
        let at = match &e {
            ConfigError::Malformed {
                what: Blamed::PlantPart(part),
                ..
            } => match part {
                PlantPart::Shape(m) | PlantPart::Entry(m, ..) => match m {
                    Matrix::A => matrices[0],
                    Matrix::B => matrices[1],
                    _ => matrices[2],
                },
                PlantPart::Settled(k) => settle_items.get(usize::from(*k)).unwrap_or(otherwise),
                PlantPart::Numerator | PlantPart::Denominator => otherwise,
            },
            _ => otherwise,
        };
        at.error(e.to_string())
    };
    let (matrices, dynamics) = match (table.get("state_space"), table.get("tf")) {
        (Some(ss), None) => {
            let parts = ss.table(&["a", "b", "c"])?;
            let (a, b, c) = (
                parts.require("a")?,
                parts.require("b")?,
                parts.require("c")?,
            );
            let matrices = LinearPlantMatrices::new(a.matrix()?, b.matrix()?, c.matrix()?, settle)
                .map_err(|e| blamed(e, [&a, &b, &c], &ss))?;
            (matrices, a)
        }
        (None, Some(tf)) => {
            let parts = tf.table(&["num", "den"])?;
            let (num, den) = (parts.require("num")?, parts.require("den")?);
            let matrices = LinearPlantMatrices::from_transfer_function(
                &num.numbers()?,
                &den.numbers()?,
                settle,
            )
            .map_err(|e| match &e {
                ConfigError::Malformed {
                    what: Blamed::PlantPart(PlantPart::Numerator),
                    ..
                } => num.error(e.to_string()),
                _ => blamed(e, [&den; 3], &den),
            })?;
            (matrices, den)
        }
        (Some(_), Some(tf)) => {
            return Err(tf.error("give the plant as state_space or as tf, not both"));
        }
        (None, None) => return Err(field.error(
            "missing key 'state_space' (matrices a, b, c), 'tf' (num, den) or 'id' (a plant the \
                 program registered) in [plant]",
        )),
    };
    if let Some(reason) = unresolved_mode(matrices.fastest_rate(), config.dt) {
        return Err(dynamics.error(reason));
    }
    Ok((name, matrices))
}

/// A plant's name: 1 to 64 letters, digits, `-` or `_`, as a law's.
fn plant_name(field: &Field<'_>) -> Walked<String> {
    let name = field.string()?;
    match plant_name_problem(name) {
        None => Ok(name.to_string()),
        Some(reason) => Err(field.error(reason)),
    }
}

#[cfg(test)]
mod tests {
    use super::super::node;
    use super::*;

    /// The `[plant]` written as `text`, read with a step `dt`, or the refusal as
    /// `line: key: reason`.
    fn plant(text: &str, dt: f64) -> Result<(String, LinearPlantMatrices), String> {
        let text = format!("[plant]\n{text}\n");
        let root = node::parse(&text).unwrap();
        let root = Field::root(&root);
        let field = root.open_table().unwrap().get("plant").unwrap();
        let config = SimConfig::new(dt, 10.0).unwrap();
        linear(&field, &config).map_err(|e| {
            let (line, _) = node::line_and_column(&text, e.span.start);
            format!("{line}: {}: {}", e.key, e.reason)
        })
    }

    const LAGGED: &str = "state_space = { a = [[0, 1, 0], [0, 0, 1], [0, 0, -10]], b = [[0], \
                          [0], [10]], c = [[1, 0, 0], [0, 1, 0]] }";

    #[test]
    fn a_plant_by_its_matrices_with_its_name_and_settled_states() {
        let (name, matrices) = plant(
            &format!("name = \"lagged\"\n{LAGGED}\nsettle = [0, 1]"),
            1e-3,
        )
        .unwrap();
        assert_eq!(name, "lagged");
        assert_eq!(
            matrices,
            LinearPlantMatrices::new(
                vec![
                    vec![0.0, 1.0, 0.0],
                    vec![0.0, 0.0, 1.0],
                    vec![0.0, 0.0, -10.0]
                ],
                vec![vec![0.0], vec![0.0], vec![10.0]],
                vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
                vec![0, 1],
            )
            .unwrap()
        );
        let (name, matrices) = plant(LAGGED, 1e-3).unwrap();
        assert_eq!(name, DEFAULT_PLANT_NAME);
        assert_eq!(matrices.settle(), [0, 1, 2]);
    }

    #[test]
    fn a_plant_by_its_transfer_function() {
        let (_, matrices) = plant("tf = { num = [1], den = [1, 0, 0] }", 1e-3).unwrap();
        assert_eq!(
            matrices,
            LinearPlantMatrices::new(
                vec![vec![0.0, 1.0], vec![0.0, 0.0]],
                vec![vec![0.0], vec![1.0]],
                vec![vec![1.0, 0.0]],
                vec![],
            )
            .unwrap()
        );
    }

    #[test]
    fn each_refusal_names_the_line_and_key_that_gave_it() {
        let refused = |text: &str| plant(text, 1e-3).unwrap_err();
        let cases = [
            (
                "state_space = { a = [[0, 1]], b = [[0]], c = [[1]] }",
                "2: plant.state_space.a: malformed plant matrix 'a': expected 1 × 1 (square)",
            ),
            (
                "[plant.state_space]\na = [[0, 1], [0, 0]]\nb = [[0, 1], [1, 0]]\nc = [[1, 0]]",
                "4: plant.state_space.b: malformed plant matrix 'b': expected 2 × 1",
            ),
            (
                "[plant.state_space]\na = [[0, 1], [0, 0]]\nb = [[0], [1]]\nc = [[1, 0, 0]]",
                "5: plant.state_space.c: malformed plant matrix 'c': expected p × 2",
            ),
            (
                "state_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0]] }\n\
                 settle = [0,\n 2]",
                "4: plant.settle[1]: malformed settled state '2': a state index must be below \
                 the plant's 2 states",
            ),
            (
                "state_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0]] }\n\
                 settle = [1, 1]",
                "3: plant.settle[1]: malformed settled state '1': named twice",
            ),
            (
                "state_space = { a = [[0, nan], [0, 0]], b = [[0], [1]], c = [[1, 0]] }",
                "2: plant.state_space.a[0][1]: expected a finite number, found NaN",
            ),
            (
                "[plant.tf]\nnum = [1, 0]\nden = [1, 1]",
                "3: plant.tf.num: malformed plant numerator '[1, 0]': the transfer function \
                 must be strictly proper",
            ),
            (
                "[plant.tf]\nnum = [1]\nden = [0, 1, 1]",
                "4: plant.tf.den: malformed plant denominator '[0, 1, 1]': its leading \
                 coefficient",
            ),
            (
                "state_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0]] }\n\
                 tf = { num = [1], den = [1, 0] }",
                "3: plant.tf: give the plant as state_space or as tf, not both",
            ),
            (
                "name = \"my plant\"",
                "2: plant.name: 'my plant' is not a name",
            ),
            ("name = \"p\"", "1: plant: missing key 'state_space'"),
            (
                "state_space = { a = [[0, 1], [0, 0]], c = [[1, 0]] }",
                "2: plant.state_space.b: missing key 'b'",
            ),
            (
                "state_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0]], d = [[0]] }",
                "2: plant.state_space.d: unknown key 'd'",
            ),
        ];
        for (text, expected) in cases {
            let message = refused(text);
            assert!(
                message.starts_with(expected),
                "{text}:\n{message}\nis not\n{expected}"
            );
        }
        let seventeen = format!(
            "state_space = {{ a = {a:?}, b = {b:?}, c = {c:?} }}",
            a = vec![vec![0; 17]; 17],
            b = vec![vec![1; 1]; 17],
            c = vec![vec![1; 17]; 1],
        );
        assert!(refused(&seventeen).contains("expected 1 to 16 rows"));
    }

    #[test]
    fn a_mode_the_step_does_not_resolve_is_refused_at_the_dynamics() {
        let fast = "state_space = { a = [[0, 1], [-4000000, 0]], b = [[0], [1]], c = [[1, 0]] }";
        let refused = plant(fast, 1e-3).unwrap_err();
        assert!(
            refused.starts_with(
                "2: plant.state_space.a: the plant's fastest mode |λ| = 2000 rad/s is not \
                 resolved by the step dt = 0.001 s (|λ|·dt ≤ 0.5, conventions §1.9): try dt ≤ \
                 0.00025 s"
            ),
            "{refused}"
        );
        assert!(plant(fast, 2e-4).is_ok());
        let lag = "tf = { num = [1], den = [1, 1000] }";
        assert!(plant(lag, 1e-3)
            .unwrap_err()
            .starts_with("2: plant.tf.den: the plant's fastest mode"));
    }
}
