//! JUnit XML for CI: one testcase per scenario × plant, one failure element per figure (or
//! verdict) outside its band.

use super::{plant_name, CheckRun};

/// Escapes text for an XML attribute or element (`&`, `<`, `>`, quotes); control characters
/// XML 1.0 cannot carry become U+FFFD.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

pub fn to_xml(run: &CheckRun) -> String {
    let tests = run.cases.len();
    let failures = run
        .cases
        .iter()
        .filter(|c| c.outside().next().is_some())
        .count();
    let time: f64 = run.cases.iter().map(|c| c.wall_s).sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(&format!(
        "<testsuites name=\"firetwin check\" tests=\"{tests}\" failures=\"{failures}\" errors=\"0\" time=\"{time:.3}\">\n"
    ));
    out.push_str(&format!(
        "  <testsuite name=\"firetwin check\" tests=\"{tests}\" failures=\"{failures}\" errors=\"0\" skipped=\"0\" time=\"{time:.3}\">\n"
    ));
    for case in &run.cases {
        let scenario = case.scenario.display().to_string();
        out.push_str(&format!(
            "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\"",
            escape(&scenario),
            plant_name(case.plant),
            case.wall_s
        ));
        let outside: Vec<_> = case.outside().collect();
        if outside.is_empty() {
            out.push_str("/>\n");
            continue;
        }
        out.push_str(">\n");
        for row in outside {
            let message = format!(
                "{}: got {}, expected {} ({})",
                row.figure,
                row.got,
                row.expected,
                row.status.label()
            );
            out.push_str(&format!(
                "      <failure type=\"{}\" message=\"{}\">{}</failure>\n",
                row.status.label(),
                escape(&message),
                escape(&format!(
                    "{} on the {} plant, {}",
                    scenario,
                    plant_name(case.plant),
                    message
                ))
            ));
        }
        out.push_str("    </testcase>\n");
    }
    out.push_str("  </testsuite>\n</testsuites>\n");
    out
}
