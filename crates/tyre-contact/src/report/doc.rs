//! A tiny document model rendered both as Markdown and as self-contained simple HTML.

use std::fmt::Write as _;

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1..=3.
    Heading(u8, String),
    /// A paragraph of plain text.
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table: header and rows (same number of cells).
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: the PNG and SVG file names (relative to the report) and a caption.
    Figure {
        /// PNG file name.
        png: String,
        /// SVG file name.
        svg: String,
        /// Caption.
        caption: String,
    },
}

/// A document: a list of blocks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Doc {
    /// The blocks, in order.
    pub blocks: Vec<Block>,
}

impl Doc {
    /// Appends a heading.
    pub fn h(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }
    /// Appends a paragraph.
    pub fn p(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Para(text.into()));
    }
    /// Appends a list.
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }
    /// Appends a table.
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        self.blocks.push(Block::Table(
            header.iter().map(|s| s.to_string()).collect(),
            rows,
        ));
    }
    /// Appends a figure.
    pub fn figure(&mut self, stem: &str, caption: impl Into<String>) {
        self.blocks.push(Block::Figure {
            png: format!("{stem}.png"),
            svg: format!("{stem}.svg"),
            caption: caption.into(),
        });
    }

    /// The document as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(s, "{} {t}\n", "#".repeat(*l as usize));
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "{t}\n");
                }
                Block::List(items) => {
                    for i in items {
                        let _ = writeln!(s, "- {i}");
                    }
                    s.push('\n');
                }
                Block::Table(h, rows) => {
                    let _ = writeln!(s, "| {} |", h.join(" | "));
                    let _ = writeln!(s, "|{}|", vec!["---"; h.len()].join("|"));
                    for r in rows {
                        let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
                        let _ = writeln!(s, "| {} |", cells.join(" | "));
                    }
                    s.push('\n');
                }
                Block::Figure { png, svg, caption } => {
                    let _ = writeln!(s, "![{caption}]({png})\n\n*{caption}* ([SVG]({svg}))\n");
                }
            }
        }
        s
    }

    /// The document as one HTML page (figures as `<img>` of the PNG, linked to the SVG).
    pub fn html(&self, title: &str) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
             <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}\
             th{{background:#eee}}img{{max-width:100%;border:1px solid #ddd}}figure{{margin:1.5em 0}}</style>\n\
             </head>\n<body>\n",
            esc(title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(s, "<h{l}>{}</h{l}>", esc(t));
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "<p>{}</p>", inline(t));
                }
                Block::List(items) => {
                    s.push_str("<ul>\n");
                    for i in items {
                        let _ = writeln!(s, "<li>{}</li>", inline(i));
                    }
                    s.push_str("</ul>\n");
                }
                Block::Table(h, rows) => {
                    s.push_str("<table>\n<tr>");
                    for c in h {
                        let _ = write!(s, "<th>{}</th>", inline(c));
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
                Block::Figure { png, svg, caption } => {
                    let _ = writeln!(
                        s,
                        "<figure><a href=\"{}\"><img src=\"{}\" alt=\"{}\"></a><figcaption>{} (<a href=\"{}\">SVG</a>)</figcaption></figure>",
                        esc(svg),
                        esc(png),
                        esc(caption),
                        inline(caption),
                        esc(svg)
                    );
                }
            }
        }
        s.push_str("</body>\n</html>\n");
        s
    }
}

/// Escapes `&`, `<`, `>` and `"` for HTML.
pub fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes and renders `code` spans (backticks) as `<code>`.
fn inline(t: &str) -> String {
    let mut out = String::new();
    for (k, part) in esc(t).split('`').enumerate() {
        if k % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_tables_and_escapes() {
        let mut d = Doc::default();
        d.h(1, "Title");
        d.p("a < b and `code`");
        d.table(&["x", "y"], vec![vec!["1".into(), "a|b".into()]]);
        d.figure("fig", "Caption");
        let md = d.markdown();
        assert!(md.contains("# Title\n"));
        assert!(md.contains("| x | y |\n|---|---|\n| 1 | a\\|b |"));
        assert!(md.contains("![Caption](fig.png)"));
        let html = d.html("T");
        assert!(html.contains("<p>a &lt; b and <code>code</code></p>"));
        assert!(html.contains("<td>a|b</td>"));
        assert!(html.contains("<img src=\"fig.png\""));
    }
}
