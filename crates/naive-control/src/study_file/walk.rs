//! Reading a [`Node`] tree with the key path of every value: typed accessors that refuse a
//! wrong type, an unknown key or a missing one with the path and the place.

use super::node::{Node, Value};
use crate::error::Words;
use crate::params::format_number;
use std::ops::Range;

/// An error at a place of the file: the key's full path, its byte range, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    /// the key's full path, e.g. `controller[1].state_space.b`
    pub key: String,
    /// where in the file
    pub span: Range<usize>,
    /// what is wrong
    pub reason: Words,
}

/// A result whose error has a place.
pub type Walked<T> = Result<T, Located>;

/// A value of the file with its key path.
#[derive(Debug, Clone)]
pub struct Field<'n> {
    path: String,
    node: &'n Node,
}

impl<'n> Field<'n> {
    /// The file's root.
    pub fn root(node: &'n Node) -> Self {
        Field {
            path: String::new(),
            node,
        }
    }

    /// The key path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The node.
    pub fn node(&self) -> &'n Node {
        self.node
    }

    /// An error at this value.
    pub fn error(&self, reason: impl Into<Words>) -> Located {
        Located {
            key: self.path.clone(),
            span: self.node.span.clone(),
            reason: reason.into(),
        }
    }

    fn wrong_type(&self, expected: &str) -> Located {
        self.error(format!(
            "expected {expected}, found {}",
            self.node.value.kind()
        ))
    }

    /// A finite number (an integer or a float).
    pub fn number(&self) -> Walked<f64> {
        match self.node.value {
            Value::Float(v) if v.is_finite() => Ok(v),
            Value::Float(v) => Err(self.error(format!("expected a finite number, found {v}"))),
            Value::Integer(v) => Ok(v as f64),
            _ => Err(self.wrong_type("a number")),
        }
    }

    /// A number `> 0`.
    pub fn positive(&self) -> Walked<f64> {
        let v = self.number()?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.error(format!(
                "{} is out of range: it must be > 0",
                format_number(v)
            )))
        }
    }

    /// A number `≥ 0`.
    pub fn non_negative(&self) -> Walked<f64> {
        let v = self.number()?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.error(format!(
                "{} is out of range: it must be ≥ 0",
                format_number(v)
            )))
        }
    }

    /// An integer in `[lo, hi]`.
    pub fn integer_in(&self, lo: i64, hi: i64) -> Walked<i64> {
        match self.node.value {
            Value::Integer(v) if (lo..=hi).contains(&v) => Ok(v),
            Value::Integer(v) => Err(self.error(format!(
                "{v} is out of range: it must be an integer in [{lo}, {hi}]"
            ))),
            _ => Err(self.wrong_type("an integer")),
        }
    }

    /// A boolean.
    pub fn boolean(&self) -> Walked<bool> {
        match self.node.value {
            Value::Boolean(v) => Ok(v),
            _ => Err(self.wrong_type("true or false")),
        }
    }

    /// A string.
    pub fn string(&self) -> Walked<&'n str> {
        match &self.node.value {
            Value::String(v) => Ok(v),
            _ => Err(self.wrong_type("a string")),
        }
    }

    /// One of `choices`, as its index.
    pub fn choice(&self, choices: &[&str]) -> Walked<usize> {
        let text = self.string()?;
        choices.iter().position(|c| *c == text).ok_or_else(|| {
            self.error(format!(
                "'{text}' is not one of: {}",
                choices
                    .iter()
                    .map(|c| format!("\"{c}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    }

    /// The items of an array, each with its path `key[i]`.
    pub fn items(&self) -> Walked<Vec<Field<'n>>> {
        match &self.node.value {
            Value::Array(items) => Ok(items
                .iter()
                .enumerate()
                .map(|(i, node)| Field {
                    path: format!("{}[{i}]", self.path),
                    node,
                })
                .collect()),
            _ => Err(self.wrong_type("an array")),
        }
    }

    /// An array of finite numbers.
    pub fn numbers(&self) -> Walked<Vec<f64>> {
        self.items()?.iter().map(Field::number).collect()
    }

    /// An array of `len` finite numbers.
    pub fn numbers_of(&self, len: usize) -> Walked<Vec<f64>> {
        let numbers = self.numbers()?;
        if numbers.len() == len {
            Ok(numbers)
        } else {
            Err(self.error(format!("expected {len} numbers, found {}", numbers.len())))
        }
    }

    /// A matrix: an array of rows, each an array of finite numbers.
    pub fn matrix(&self) -> Walked<Vec<Vec<f64>>> {
        self.items()?
            .iter()
            .map(|row| match row.node.value {
                Value::Array(_) => row.numbers(),
                _ => Err(row.error(format!(
                    "expected a row of numbers such as [1.0, 2.0], found {}",
                    row.node.value.kind()
                ))),
            })
            .collect()
    }

    /// A table whose keys must all be among `allowed`.
    pub fn table(&self, allowed: &[&str]) -> Walked<Table<'n>> {
        let Value::Table(entries) = &self.node.value else {
            return Err(self.wrong_type("a table"));
        };
        let mut fields = Vec::with_capacity(entries.len());
        for (key, key_span, node) in entries {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if !allowed.contains(&key.as_str()) {
                return Err(Located {
                    key: path,
                    span: key_span.clone(),
                    reason: format!(
                        "unknown key '{key}'{}",
                        if allowed.is_empty() {
                            String::new()
                        } else {
                            format!(" (expected one of: {})", allowed.join(", "))
                        }
                    )
                    .into(),
                });
            }
            fields.push((key.as_str(), Field { path, node }));
        }
        Ok(Table {
            field: self.clone(),
            fields,
        })
    }

    /// A table with any keys (the caller checks them).
    pub fn open_table(&self) -> Walked<Table<'n>> {
        let Value::Table(entries) = &self.node.value else {
            return Err(self.wrong_type("a table"));
        };
        let keys: Vec<&str> = entries.iter().map(|(k, _, _)| k.as_str()).collect();
        self.table(&keys)
    }
}

/// A table's entries, in the file's order.
#[derive(Debug, Clone)]
pub struct Table<'n> {
    field: Field<'n>,
    fields: Vec<(&'n str, Field<'n>)>,
}

impl<'n> Table<'n> {
    /// The table itself, as a field.
    pub fn field(&self) -> &Field<'n> {
        &self.field
    }

    /// The entry `key`, if written.
    pub fn get(&self, key: &str) -> Option<Field<'n>> {
        self.fields
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, field)| field.clone())
    }

    /// The entry `key`, which must be written.
    pub fn require(&self, key: &str) -> Walked<Field<'n>> {
        self.get(key).ok_or_else(|| {
            let path = if self.field.path.is_empty() {
                key.to_string()
            } else {
                format!("{}.{key}", self.field.path)
            };
            Located {
                key: path,
                span: self.field.node.span.clone(),
                reason: format!(
                    "missing key '{key}' in {}",
                    if self.field.path.is_empty() {
                        "the file".to_string()
                    } else {
                        format!("[{}]", self.field.path)
                    }
                )
                .into(),
            }
        })
    }

    /// The entries in the file's order.
    pub fn entries(&self) -> &[(&'n str, Field<'n>)] {
        &self.fields
    }
}
