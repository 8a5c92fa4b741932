//! Where things sit in a TOML text, for error messages that name a line: a dotted key's byte
//! range and a byte offset's line and column. Shared by the scenario and the powder file.

use std::ops::Range;

/// Where the dotted `key` (`time.control_period_s`) is written in `text`: the key's byte
/// range, if the text sets it (as a table's key, a dotted key or in an inline table).
pub fn key_span(text: &str, key: &str) -> Option<Range<usize>> {
    let doc = toml_edit::Document::parse(text).ok()?;
    let mut table = doc.as_item().as_table_like()?;
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        if parts.peek().is_none() {
            return table.key(part)?.span();
        }
        table = table.get(part)?.as_table_like()?;
    }
    None
}

/// Line and column (1-based, the column in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}
