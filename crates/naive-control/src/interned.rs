//! Names and parameter tables of laws made at run time, such as a study file's state-space
//! controllers.
//!
//! The engine holds a law's name and parameter table as `'static` data: the built-in laws'
//! are constants, and results borrow them without copies. A law defined at run time has its
//! name and table leaked once; asking again for the same text or the same table returns the
//! first copy, so reading the same study file any number of times leaks nothing more. What
//! one process can leak is bounded by what it reads (study files are size-limited).
//! `std` has no interner and the crates that do intern only strings, so this is written here.

use crate::params::ParamSpec;
use std::collections::{HashMap, HashSet};
use std::sync::{LazyLock, Mutex, MutexGuard};

static NAMES: LazyLock<Mutex<HashSet<&'static str>>> = LazyLock::new(Default::default);
static TABLES: LazyLock<Mutex<HashMap<String, &'static [ParamSpec]>>> =
    LazyLock::new(Default::default);

/// A poisoned lock still holds a consistent set: entries are only ever inserted whole.
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// `text` as a `'static` string, shared with every earlier call for the same text.
///
/// ```
/// let a = naive_control::interned::name("filtered-pd");
/// let b = naive_control::interned::name(&String::from("filtered-pd"));
/// assert!(std::ptr::eq(a, b));
/// ```
pub fn name(text: &str) -> &'static str {
    let mut names = lock(&NAMES);
    if let Some(&known) = names.get(text) {
        return known;
    }
    let leaked: &'static str = Box::leak(text.to_owned().into_boxed_str());
    names.insert(leaked);
    leaked
}

/// `specs` as a `'static` table, shared with every earlier call for an equal table (same
/// names, values, ranges and documentation).
pub fn param_table(specs: Vec<ParamSpec>) -> &'static [ParamSpec] {
    let key = format!("{specs:?}");
    let mut tables = lock(&TABLES);
    if let Some(&known) = tables.get(&key) {
        return known;
    }
    let leaked: &'static [ParamSpec] = Box::leak(specs.into_boxed_slice());
    tables.insert(key, leaked);
    leaked
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Interval;

    #[test]
    fn equal_tables_share_one_copy_and_different_ones_do_not() {
        let table = |nominal| {
            vec![ParamSpec::real(
                name("k"),
                nominal,
                Interval::REAL,
                name("gain"),
            )]
        };
        let a = param_table(table(1.0));
        let b = param_table(table(1.0));
        let c = param_table(table(2.0));
        assert!(std::ptr::eq(a, b));
        assert!(!std::ptr::eq(a, c));
        assert_eq!(c[0].nominal, 2.0);
    }
}
