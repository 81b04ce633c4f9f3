//! The report document: sections of text, tables and figures, written as Markdown and HTML, and
//! the numbers behind them as JSON.

use std::fmt::Write as _;

/// One piece of a section.
#[derive(Debug, Clone)]
pub enum Block {
    /// A paragraph (Markdown inline syntax: `code`, **bold**).
    Text(String),
    /// A table with a header row.
    Table {
        /// Column titles.
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
    },
    /// A picture written beside the report.
    Figure {
        /// File name relative to the report.
        file: String,
        /// Caption.
        caption: String,
    },
}

/// One section of the report: what the paper states and what this run measured.
#[derive(Debug, Clone)]
pub struct Section {
    /// Anchor.
    pub id: String,
    /// Heading.
    pub title: String,
    /// What the paper states (quoted or summarised).
    pub paper: String,
    /// This run's results.
    pub blocks: Vec<Block>,
}

impl Section {
    /// An empty section.
    pub fn new(id: &str, title: &str, paper: &str) -> Self {
        Self {
            id: id.into(),
            title: title.into(),
            paper: paper.into(),
            blocks: Vec::new(),
        }
    }

    /// Appends a paragraph.
    pub fn text(&mut self, t: impl Into<String>) {
        self.blocks.push(Block::Text(t.into()));
    }

    /// Appends a table.
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        let header = header.iter().map(|s| s.to_string()).collect();
        self.blocks.push(Block::Table { header, rows });
    }

    /// Appends a figure.
    pub fn figure(&mut self, file: &str, caption: impl Into<String>) {
        self.blocks.push(Block::Figure {
            file: file.into(),
            caption: caption.into(),
        });
    }
}

/// The whole report.
#[derive(Debug, Clone, Default)]
pub struct Document {
    /// Title.
    pub title: String,
    /// Lines under the title (machine, settings, run time).
    pub preamble: Vec<String>,
    /// Sections in order.
    pub sections: Vec<Section>,
}

impl Document {
    /// Markdown rendering.
    pub fn to_markdown(&self) -> String {
        let mut s = format!("# {}\n\n", self.title);
        for line in &self.preamble {
            let _ = writeln!(s, "{line}  ");
        }
        s.push('\n');
        for sec in &self.sections {
            let _ = writeln!(s, "## {}\n", sec.title);
            let _ = writeln!(s, "> **Paper:** {}\n", sec.paper);
            for b in &sec.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(s, "{t}\n");
                    }
                    Block::Table { header, rows } => {
                        let _ = writeln!(s, "| {} |", md_cells(header));
                        let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
                        for r in rows {
                            let _ = writeln!(s, "| {} |", md_cells(r));
                        }
                        s.push('\n');
                    }
                    Block::Figure { file, caption } => {
                        let _ = writeln!(s, "![{caption}]({file})\n\n*{caption}*\n");
                    }
                }
            }
        }
        s
    }

    /// HTML rendering (self-contained apart from the figure files).
    pub fn to_html(&self) -> String {
        let mut s =
            String::from("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        let _ = writeln!(s, "<title>{}</title>", esc(&self.title));
        s.push_str(
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;\
             line-height:1.45}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid \
             #bbb;padding:3px 8px;text-align:right}th{background:#eee}blockquote{background:#f6f6f0;\
             border-left:4px solid #cc9;margin:1em 0;padding:.5em 1em}figure{margin:1em 0}\
             img{max-width:100%;border:1px solid #ddd}code{background:#f2f2f2}</style>\n",
        );
        s.push_str("</head>\n<body>\n");
        let _ = writeln!(s, "<h1>{}</h1>", esc(&self.title));
        s.push_str("<p>");
        for line in &self.preamble {
            let _ = writeln!(s, "{}<br>", inline(line));
        }
        s.push_str("</p>\n<ul>\n");
        for sec in &self.sections {
            let _ = writeln!(
                s,
                "<li><a href=\"#{}\">{}</a></li>",
                sec.id,
                esc(&sec.title)
            );
        }
        s.push_str("</ul>\n");
        for sec in &self.sections {
            let _ = writeln!(s, "<h2 id=\"{}\">{}</h2>", sec.id, esc(&sec.title));
            let _ = writeln!(
                s,
                "<blockquote><b>Paper:</b> {}</blockquote>",
                inline(&sec.paper)
            );
            for b in &sec.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(s, "<p>{}</p>", inline(t));
                    }
                    Block::Table { header, rows } => {
                        s.push_str("<table>\n<tr>");
                        for h in header {
                            let _ = write!(s, "<th>{}</th>", inline(h));
                        }
                        s.push_str("</tr>\n");
                        for r in rows {
                            s.push_str("<tr>");
                            for c in r {
                                let _ = write!(s, "<td>{}</td>", inline(c));
                            }
                            s.push_str("</tr>\n");
                        }
                        s.push_str("</table>\n");
                    }
                    Block::Figure { file, caption } => {
                        let _ = writeln!(
                            s,
                            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
                            esc(file),
                            esc(caption),
                            inline(caption)
                        );
                    }
                }
            }
        }
        s.push_str("</body>\n</html>\n");
        s
    }
}

/// Table cells joined for Markdown, with the pipes inside cells escaped.
fn md_cells(cells: &[String]) -> String {
    cells
        .iter()
        .map(|c| c.replace('|', "\\|"))
        .collect::<Vec<_>>()
        .join(" | ")
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes and turns `code` and **bold** into HTML.
fn inline(t: &str) -> String {
    let e = esc(t);
    let mut out = String::new();
    for (i, part) in e.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, p) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<b>{p}</b>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

/// A number with `sig` significant digits, in plain or scientific notation as fits.
pub fn num(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..5).contains(&mag) {
        let decimals = (sig as i32 - 1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{:.*e}", sig.saturating_sub(1), x)
    }
}
