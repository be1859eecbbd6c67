//! One table of the report as values: its columns, its rows of cells (text, sort key, whether
//! it differs from the paper, an explanation). Each table's module builds it once from its
//! data; [`Table::to_markdown`] writes it into the Markdown files and [`super::html::table`]
//! onto the web page, so a column added to the table is in both.
//!
//! ```
//! use naive_control::report::table::{Cell, Column, Table};
//!
//! let table = Table::new(
//!     "t",
//!     "A table",
//!     vec![Column::left("law"), Column::right("NAST (s)")],
//!     vec![vec![Cell::code("pd"), Cell::number("4.20", Some(4.2)).differing(true)]],
//! );
//! assert_eq!(
//!     table.to_markdown(),
//!     "| law | NAST (s) |\n|---|---:|\n| `pd` | 4.20 **≠** |\n"
//! );
//! ```

/// How a column's cells sit in the Markdown table (the web page aligns a cell by whether it
/// is a number).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// flush left (`---`)
    Left,
    /// flush right (`---:`)
    Right,
    /// centred (`:-:`)
    Center,
}

impl Align {
    /// The cell of the Markdown separator row.
    fn rule(self) -> &'static str {
        match self {
            Align::Left => "---",
            Align::Right => "---:",
            Align::Center => ":-:",
        }
    }
}

/// One column: its heading and its alignment in Markdown.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// the heading on the web page
    pub heading: String,
    /// the heading in Markdown, where it is shorter than the page's (`None`: the same)
    pub markdown_heading: Option<String>,
    /// where its cells sit in Markdown
    pub align: Align,
}

impl Column {
    /// A column of `align`ed cells under `heading`.
    pub fn new(heading: impl Into<String>, align: Align) -> Self {
        Column {
            heading: heading.into(),
            markdown_heading: None,
            align,
        }
    }

    /// A column flush left.
    pub fn left(heading: impl Into<String>) -> Self {
        Column::new(heading, Align::Left)
    }

    /// A column flush right.
    pub fn right(heading: impl Into<String>) -> Self {
        Column::new(heading, Align::Right)
    }

    /// A column centred.
    pub fn center(heading: impl Into<String>) -> Self {
        Column::new(heading, Align::Center)
    }

    /// This column headed `heading` in Markdown.
    pub fn in_markdown(mut self, heading: impl Into<String>) -> Self {
        self.markdown_heading = Some(heading.into());
        self
    }

    fn markdown(&self) -> &str {
        self.markdown_heading.as_deref().unwrap_or(&self.heading)
    }
}

/// One cell of a table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cell {
    /// the text shown
    pub text: String,
    /// the number a column is sorted by on the page (`None`: sorted by the text; a missing
    /// number sorts last)
    pub sort: Option<f64>,
    /// whether the value disagrees with the paper's (marked `≠`, not by colour alone)
    pub differs: bool,
    /// an explanation the page shows on demand (a `<details>` in the cell); the Markdown files
    /// give it in their own words below the table
    pub details: Vec<String>,
    /// whether the text is code (an id)
    pub code: bool,
    /// the whole cell as Markdown, where it says more than the text and its mark (`None`:
    /// the text, in backticks when it is code, then the table's mark when it differs)
    pub markdown: Option<String>,
}

impl Cell {
    /// A cell of text.
    pub fn text(text: impl Into<String>) -> Self {
        Cell {
            text: text.into(),
            ..Cell::default()
        }
    }

    /// A cell of code, such as an id.
    pub fn code(text: impl Into<String>) -> Self {
        Cell {
            code: true,
            ..Cell::text(text)
        }
    }

    /// A numeric cell: `text` shows `value`, and the column sorts by it (a missing value sorts
    /// last).
    pub fn number(text: impl Into<String>, value: Option<f64>) -> Self {
        Cell {
            sort: Some(value.unwrap_or(f64::INFINITY)),
            ..Cell::text(text)
        }
    }

    /// This cell, marked as differing from the paper when `differs`.
    pub fn differing(mut self, differs: bool) -> Self {
        self.differs = differs;
        self
    }

    /// This cell with `details` shown on demand.
    pub fn with_details(mut self, details: Vec<String>) -> Self {
        self.details = details;
        self
    }

    /// This cell written as `markdown` in the Markdown table.
    pub fn in_markdown(mut self, markdown: impl Into<String>) -> Self {
        self.markdown = Some(markdown.into());
        self
    }

    fn to_markdown(&self, mark: Mark) -> String {
        if let Some(markdown) = &self.markdown {
            return markdown.clone();
        }
        let text = if self.code {
            format!("`{}`", self.text)
        } else {
            self.text.clone()
        };
        if self.differs {
            format!("{text}{}", mark.text())
        } else {
            text
        }
    }
}

/// How the Markdown marks a cell that differs from the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mark {
    /// ` **≠**`
    #[default]
    Strong,
    /// ` ≠`
    Plain,
}

impl Mark {
    fn text(self) -> &'static str {
        match self {
            Mark::Strong => " **≠**",
            Mark::Plain => " ≠",
        }
    }
}

/// A table of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// its anchor on the page (`table1`, `table2`, …)
    pub id: String,
    /// its caption on the page (the Markdown files introduce a table in their own prose)
    pub caption: String,
    /// the columns
    pub columns: Vec<Column>,
    /// the rows, a cell per column
    pub rows: Vec<Vec<Cell>>,
    /// how the Markdown marks a cell that differs from the paper
    pub mark: Mark,
}

impl Table {
    /// The table `id` captioned `caption`, with its columns and rows.
    pub fn new(
        id: impl Into<String>,
        caption: impl Into<String>,
        columns: Vec<Column>,
        rows: Vec<Vec<Cell>>,
    ) -> Self {
        Table {
            id: id.into(),
            caption: caption.into(),
            columns,
            rows,
            mark: Mark::default(),
        }
    }

    /// This table with differing cells marked `mark` in Markdown.
    pub fn marked(mut self, mark: Mark) -> Self {
        self.mark = mark;
        self
    }

    /// The table as a Markdown table: the headings, the alignment row, a line per row.
    pub fn to_markdown(&self) -> String {
        let line = |cells: Vec<String>| {
            let mut line = String::from("|");
            for cell in cells {
                line.push(' ');
                line.push_str(&cell);
                line.push_str(" |");
            }
            line.push('\n');
            line
        };
        let mut md = line(
            self.columns
                .iter()
                .map(|c| c.markdown().to_string())
                .collect(),
        );
        md.push('|');
        for column in &self.columns {
            md.push_str(column.align.rule());
            md.push('|');
        }
        md.push('\n');
        for row in &self.rows {
            md.push_str(&line(
                row.iter().map(|c| c.to_markdown(self.mark)).collect(),
            ));
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_shows_each_cell_as_its_table_marks_it() {
        let table = Table::new(
            "t",
            "T",
            vec![
                Column::left("id"),
                Column::center("ok").in_markdown("ok?"),
                Column::right("n"),
            ],
            vec![vec![
                Cell::code("a"),
                Cell::text("no").differing(true).in_markdown("**no**"),
                Cell::number("2", Some(2.0)).differing(true),
            ]],
        );
        assert_eq!(
            table.to_markdown(),
            "| id | ok? | n |\n|---|:-:|---:|\n| `a` | **no** | 2 **≠** |\n"
        );
        assert_eq!(
            table.marked(Mark::Plain).to_markdown(),
            "| id | ok? | n |\n|---|:-:|---:|\n| `a` | **no** | 2 ≠ |\n"
        );
    }

    #[test]
    fn a_table_without_rows_is_its_headings() {
        let table = Table::new("t", "T", vec![Column::left("controller")], Vec::new());
        assert_eq!(table.to_markdown(), "| controller |\n|---|\n");
    }
}
