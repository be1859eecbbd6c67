//! A study file as a tree of values that remember where they were written, so that every
//! error names the key's full path and its line.
//!
//! `toml_edit` parses and keeps each key's and value's byte range; this module copies its
//! document into a small tree of [`Node`]s. Walking that tree by hand (rather than deriving
//! `Deserialize` for the schema) is what lets a message say `controller[1].state_space.b`,
//! line 14, "expected 1 × 2", and check ranges that serde cannot express.

use std::ops::Range;
use toml_edit::{ImDocument, Item, Table, TableLike};

/// A value with its byte range in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// where the value is written
    pub span: Range<usize>,
    /// the value
    pub value: Value,
}

/// A TOML value whose parts are [`Node`]s.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// a table, its entries in the file's order: key, the key's byte range, the value
    Table(Vec<(String, Range<usize>, Node)>),
    /// an array
    Array(Vec<Node>),
    /// a float
    Float(f64),
    /// an integer
    Integer(i64),
    /// a boolean
    Boolean(bool),
    /// a string
    String(String),
}

impl Value {
    /// The kind of value, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Table(_) => "a table",
            Value::Array(_) => "an array",
            Value::Float(_) => "a float",
            Value::Integer(_) => "an integer",
            Value::Boolean(_) => "a boolean",
            Value::String(_) => "a string",
        }
    }
}

const DATETIME_REFUSED: &str = "a date or time is not a value of a study file";

/// The entries of a table of either kind; an implicit table (made by a dotted key or a
/// `[a.b]` header) has no span of its own and takes `fallback`, its key's.
fn table(
    table: &dyn TableLike,
    own: Option<Range<usize>>,
    fallback: Range<usize>,
) -> Result<Node, SyntaxError> {
    let span = own.unwrap_or(fallback);
    let mut entries = Vec::new();
    for (key, item) in table.iter() {
        let key_span = table
            .key(key)
            .and_then(|k| k.span())
            .unwrap_or_else(|| span.clone());
        if let Some(node) = item_node(item, key_span.clone())? {
            entries.push((key.to_string(), key_span, node));
        }
    }
    Ok(Node {
        span,
        value: Value::Table(entries),
    })
}

fn item_node(item: &Item, fallback: Range<usize>) -> Result<Option<Node>, SyntaxError> {
    Ok(Some(match item {
        Item::None => return Ok(None),
        Item::Value(v) => value_node(v, fallback)?,
        Item::Table(t) => table(t, t.span(), fallback)?,
        Item::ArrayOfTables(tables) => {
            let span = tables.span().unwrap_or_else(|| fallback.clone());
            let items = tables
                .iter()
                .map(|t: &Table| table(t, t.span(), span.clone()))
                .collect::<Result<_, _>>()?;
            Node {
                span,
                value: Value::Array(items),
            }
        }
    }))
}

fn value_node(v: &toml_edit::Value, fallback: Range<usize>) -> Result<Node, SyntaxError> {
    use toml_edit::Value as V;
    let span = v.span().unwrap_or(fallback);
    let value = match v {
        V::String(s) => Value::String(s.value().clone()),
        V::Integer(i) => Value::Integer(*i.value()),
        V::Float(f) => Value::Float(*f.value()),
        V::Boolean(b) => Value::Boolean(*b.value()),
        V::Datetime(_) => {
            return Err(SyntaxError {
                span: Some(span),
                message: DATETIME_REFUSED.to_string(),
            })
        }
        V::Array(items) => Value::Array(
            items
                .iter()
                .map(|item| value_node(item, span.clone()))
                .collect::<Result<_, _>>()?,
        ),
        V::InlineTable(t) => return table(t, t.span(), span),
    };
    Ok(Node { span, value })
}

/// A syntax error of the file, with its byte range if the parser gave one.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    /// where
    pub span: Option<Range<usize>>,
    /// what the parser says
    pub message: String,
}

/// Parse `text` into a tree of [`Node`]s (the whole file is a table).
pub fn parse(text: &str) -> Result<Node, SyntaxError> {
    let document = ImDocument::parse(text).map_err(|e| SyntaxError {
        message: reason_of(text, e.span(), e.message().trim()),
        span: e.span(),
    })?;
    table(document.as_table(), Some(0..text.len()), 0..text.len())
}

/// The parser's `message`, or, where it gives none (as for a control character), what stands
/// at the start of `span`: every refusal says why.
fn reason_of(text: &str, span: Option<Range<usize>>, message: &str) -> String {
    if !message.is_empty() {
        return message.to_string();
    }
    let found = span
        .and_then(|span| text.get(span.start..))
        .and_then(|rest| rest.chars().next());
    match found {
        Some(c) if c.is_control() => format!(
            "the control character U+{:04X} is not allowed in TOML (inside a string, write \
             it as the escape \\u{:04X})",
            c as u32, c as u32
        ),
        Some(c) => format!("unexpected '{c}'"),
        None => "unexpected end of file".to_string(),
    }
}

/// The 1-based line and column of byte `offset` of `text`.
pub fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_and_key_keeps_its_place() {
        let text = "[simulation]\ndt = 0.001\n\n[[controller]]\nid = \"pd\"\nset = { k1 = 2 }\n";
        let root = parse(text).unwrap();
        let Value::Table(entries) = &root.value else {
            panic!("not a table")
        };
        let (key, _, simulation) = &entries[0];
        assert_eq!(key, "simulation");
        let Value::Table(inner) = &simulation.value else {
            panic!()
        };
        let (key, key_span, dt) = &inner[0];
        assert_eq!(key, "dt");
        assert_eq!(line_and_column(text, key_span.start), (2, 1));
        assert_eq!(dt.value, Value::Float(0.001));
        assert_eq!(&text[dt.span.clone()], "0.001");
        let (_, _, controllers) = &entries[1];
        let Value::Array(list) = &controllers.value else {
            panic!()
        };
        let Value::Table(pd) = &list[0].value else {
            panic!()
        };
        let (_, _, set) = &pd[1];
        let Value::Table(gains) = &set.value else {
            panic!()
        };
        assert_eq!(gains[0].2.value, Value::Integer(2));
        assert_eq!(line_and_column(text, gains[0].2.span.start).0, 6);
    }

    #[test]
    fn dotted_keys_are_tables() {
        let root = parse("[sweep]\nappendage.m0 = [0.2]\nappendage.k = [1, 2]\n").unwrap();
        let Value::Table(top) = &root.value else {
            panic!()
        };
        let Value::Table(sweep) = &top[0].2.value else {
            panic!()
        };
        let Value::Table(appendage) = &sweep[0].2.value else {
            panic!()
        };
        assert_eq!(appendage[0].0, "m0");
        assert_eq!(appendage[1].0, "k");
    }

    #[test]
    fn every_syntax_error_has_a_reason() {
        for text in [
            "a = 1\nb = \"x\0y\"\n",
            "a = 1\n\0\n",
            "x = \0",
            "[t]\nk = 1\u{7}\n",
        ] {
            let error = parse(text).unwrap_err();
            assert!(!error.message.is_empty(), "{text:?}");
        }
        assert_eq!(
            reason_of("a = 1\n\0\n", Some(6..7), ""),
            "the control character U+0000 is not allowed in TOML (inside a string, write it \
             as the escape \\u0000)"
        );
        assert_eq!(reason_of("a = ", Some(4..4), ""), "unexpected end of file");
        assert_eq!(reason_of("a = ]", Some(4..5), ""), "unexpected ']'");
    }

    #[test]
    fn syntax_errors_and_dates_are_reported() {
        let error = parse("a = [1, \n").unwrap_err();
        assert!(error.span.is_some());
        let error = parse("when = 1979-05-27T07:32:00Z\n").unwrap_err();
        assert!(error.message.contains("date"), "{}", error.message);
    }
}
