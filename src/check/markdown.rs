//! `firetwin check --markdown FILE`: the figures of the runs a check made, as a Markdown page
//! (the project's `docs/status.md`): one row per scenario × plant, the paper's case beside
//! the paper, and what `firetwin run` prints for it.
//!
//! Everything on the page comes from the reports (deterministic: no wall-clock figure), in
//! the check's order (file order, then plant), so the same scenarios give the same bytes
//! whatever `--jobs`. A test compares the committed page with what the binary writes.

use std::fmt::Write;

use serde_json::Value;

use super::{lookup, plant_name, Case, CheckRun, Ran};

/// The scenario whose runs are set beside the paper's figures: the paper's own case.
pub const PAPER_CASE: &str = "class_20a";

/// The command that writes the page, as the page states it.
pub const REGENERATE: &str = "cargo run --release -- check --markdown docs/status.md";

fn num(json: &Value, key: &str) -> Option<f64> {
    lookup(json, key).and_then(Value::as_f64)
}

/// `key` to `decimals`, or "—" when the report has no number there (null, refused).
fn fixed(json: &Value, key: &str, decimals: usize) -> String {
    num(json, key).map_or("—".into(), |v| format!("{v:.decimals$}"))
}

/// Three values `KEY.x`, `KEY.y`, `KEY.z` as `x / y / z`.
fn xyz(json: &Value, key: &str, decimals: usize) -> String {
    ["x", "y", "z"]
        .map(|c| fixed(json, &format!("{key}.{c}"), decimals))
        .join(" / ")
}

fn stem(case: &Case) -> String {
    case.scenario.file_stem().map_or_else(
        || case.scenario.display().to_string(),
        |s| s.to_string_lossy().into(),
    )
}

/// Markdown table cell text: no pipes or line breaks.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// The `sim:` line of a summary without its wall-clock part.
fn without_wall_clock(summary: &str) -> String {
    summary
        .lines()
        .map(
            |l| match (l.starts_with("sim: "), l.find(" simulated in ")) {
                (true, Some(i)) => format!("{} simulated", &l[..i]),
                _ => l.to_string(),
            },
        )
        .collect::<Vec<_>>()
        .join("\n")
}

/// The page.
pub fn to_markdown(run: &CheckRun) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Status: the shipped scenarios' figures\n");
    let _ = writeln!(
        out,
        "Written by `firetwin check --markdown` from the runs `firetwin check` makes (every \
         scenario with an expect file, on each plant it names); not edited by hand. \
         Regenerate it with\n\n    {REGENERATE}\n\n`tests/check_cli.rs` fails when this \
         file differs from what the binary writes. Every figure is simulated and \
         deterministic (no wall-clock figure). Times are from K1 (Stage I's start); the \
         chassis and nozzle errors are taken over Stage I; \"agent\" is the charge used; \
         \"burning\" the cells still burning at the end, of all the fire's cells. What each \
         figure is (by construction, predicted, calibrated) is in [model.md](model.md); \
         the inputs every verdict rests on are in [assumptions.md](assumptions.md).\n"
    );

    let _ = writeln!(out, "## Every scenario on each plant\n");
    let _ = writeln!(
        out,
        "| scenario | plant | verdict | Stage I (s) | total (s) | discharge (s) | max e1 (mm) \
         | max e2 (mm) | max e3 (°) | nozzle mean X / Y / Z (mm) | nozzle max X / Y / Z (mm) \
         | agent (kg) | burning (cells) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in &run.cases {
        let name = stem(case);
        let plant = plant_name(case.plant);
        match &case.ran {
            Ran::Report { verdict, json, .. } => {
                let cells = match (num(json, "flames.burning_cells"), num(json, "flames.cells")) {
                    (Some(b), Some(c)) => format!("{b} of {c}"),
                    _ => "—".into(),
                };
                let _ = writeln!(
                    out,
                    "| {name} | {plant} | {verdict} | {} | {} | {} | {} | {} | {} | {} | {} | {} \
                     / {} | {cells} |",
                    fixed(json, "timing_s.stage1", 3),
                    fixed(json, "timing_s.total", 3),
                    fixed(json, "timing_s.discharge", 1),
                    fixed(json, "chassis_tracking.max_e1_mm", 2),
                    fixed(json, "chassis_tracking.max_e2_mm", 2),
                    fixed(json, "chassis_tracking.max_e3_deg", 3),
                    xyz(json, "arm_tracking.mean_abs_mm", 2),
                    xyz(json, "arm_tracking.max_abs_mm", 2),
                    fixed(json, "agent.used_kg", 2),
                    fixed(json, "agent.charge_kg", 1),
                );
            }
            Ran::Refused(_) => {
                let _ = writeln!(
                    out,
                    "| {name} | {plant} | refused | — | — | — | — | — | — | — | — | — | — |"
                );
            }
        }
    }

    let _ = writeln!(out, "\nWhy each verdict:\n");
    let _ = writeln!(out, "| scenario | plant | reason |");
    let _ = writeln!(out, "|---|---|---|");
    for case in &run.cases {
        let reason = match &case.ran {
            Ran::Report { reason, .. } => reason.as_str(),
            Ran::Refused(message) => message.as_str(),
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            stem(case),
            plant_name(case.plant),
            cell(reason)
        );
    }

    paper_comparison(&mut out, run);
    out
}

/// The paper's case beside the paper, and its summary on the Rapier plant (else the first
/// plant it ran on).
fn paper_comparison(out: &mut String, run: &CheckRun) {
    let cases: Vec<(&Case, &Value)> = run
        .cases
        .iter()
        .filter(|c| stem(c) == PAPER_CASE)
        .filter_map(|c| match &c.ran {
            Ran::Report { json, .. } => Some((c, json)),
            Ran::Refused(_) => None,
        })
        .collect();
    let Some(&(_, paper)) = cases.first() else {
        return;
    };
    let _ = writeln!(
        out,
        "\n## The paper's case ({PAPER_CASE}) beside the paper\n\n*By construction*: the \
         edge and Stage I times follow from the 0.86 m standoff, chosen from the paper's \
         timing. *Predicted*: the tracking figures on the physics (Rapier) plant. On the \
         model-only plant the controllers track their own equations, so its tracking figures \
         are no check of them. Stage II and the verdict rest on the fire and agent \
         calibrations.\n"
    );
    let mut header = String::from("| figure |");
    let mut rule = String::from("|---|");
    for (case, _) in &cases {
        let _ = write!(header, " {} |", plant_name(case.plant));
        rule.push_str("---|");
    }
    header.push_str(" paper |");
    rule.push_str("---|");
    let _ = writeln!(out, "{header}\n{rule}");
    let row = |out: &mut String, label: &str, ours: &dyn Fn(&Value) -> String, theirs: String| {
        let mut line = format!("| {label} |");
        for (_, json) in &cases {
            let _ = write!(line, " {} |", ours(json));
        }
        let _ = writeln!(out, "{line} {theirs} |");
    };
    let f = |key: &'static str, d: usize| move |j: &Value| fixed(j, key, d);
    row(
        out,
        "mean edge (s)",
        &f("timing_s.mean_edge", 3),
        fixed(paper, "paper.edge_s", 3),
    );
    row(
        out,
        "Stage I (s)",
        &f("timing_s.stage1", 3),
        fixed(paper, "paper.stage1_s", 3),
    );
    row(
        out,
        "Stage II (s)",
        &f("timing_s.stage2", 3),
        fixed(paper, "paper.stage2_s", 3),
    );
    row(
        out,
        "total (s)",
        &f("timing_s.total", 3),
        fixed(paper, "paper.total_s", 3),
    );
    row(
        out,
        "chassis max e1 (mm)",
        &f("chassis_tracking.max_e1_mm", 2),
        fixed(paper, "paper.max_e1_mm", 2),
    );
    row(
        out,
        "chassis max e2 (mm)",
        &f("chassis_tracking.max_e2_mm", 2),
        fixed(paper, "paper.max_e2_mm", 2),
    );
    row(
        out,
        "chassis max e3 (°), against heading + modelled sideslip",
        &f("chassis_tracking.max_e3_deg", 3),
        fixed(paper, "paper.max_e3_deg", 3),
    );
    row(
        out,
        "largest measured sideslip (°)",
        &f("chassis_tracking.max_sideslip_deg", 2),
        "—".into(),
    );
    let band = format!(
        "settle (s), band {} mm / {} mm / {}°",
        num(paper, "chassis_tracking.settle_band.e1_m")
            .map_or("—".into(), |v| format!("{}", v * 1e3)),
        num(paper, "chassis_tracking.settle_band.e2_m")
            .map_or("—".into(), |v| format!("{}", v * 1e3)),
        fixed(paper, "chassis_tracking.settle_band.e3_deg", 2),
    );
    row(
        out,
        &band,
        &|j: &Value| match lookup(j, "chassis_tracking.settle_s") {
            Some(Value::Null) => "never".into(),
            _ => fixed(j, "chassis_tracking.settle_s", 3),
        },
        fixed(paper, "paper.settle_s", 1),
    );
    row(
        out,
        "nozzle mean X / Y / Z (mm), in the passes",
        &|j: &Value| xyz(j, "arm_tracking.mean_abs_mm", 2),
        xyz(paper, "paper.nozzle_mean_abs_mm", 1),
    );
    row(
        out,
        "nozzle max X / Y / Z (mm), in the passes",
        &|j: &Value| xyz(j, "arm_tracking.max_abs_mm", 2),
        "—".into(),
    );
    row(
        out,
        "peak chassis ground speed, measured / rated (m/s)",
        &|j: &Value| {
            format!(
                "{} / {}",
                fixed(j, "peaks.chassis_speed_mps", 3),
                fixed(j, "peaks.chassis_speed_limit_mps", 2)
            )
        },
        "—".into(),
    );
    row(
        out,
        "peak nozzle speed in the passes, measured / rated (m/s)",
        &|j: &Value| {
            format!(
                "{} / {}",
                fixed(j, "peaks.nozzle_pass_speed_mps", 3),
                fixed(j, "peaks.nozzle_speed_limit_mps", 2)
            )
        },
        "—".into(),
    );
    row(
        out,
        "peak joint rates θ1 … θ4, measured (rad/s)",
        &|j: &Value| {
            (0..4)
                .map(|i| fixed(j, &format!("peaks.joint_rate_rps.{i}"), 2))
                .collect::<Vec<_>>()
                .join(" / ")
        },
        "—".into(),
    );
    row(
        out,
        "agent used / charge (kg)",
        &|j: &Value| {
            format!(
                "{} / {}",
                fixed(j, "agent.used_kg", 2),
                fixed(j, "agent.charge_kg", 1)
            )
        },
        "—".into(),
    );

    let shown = cases
        .iter()
        .find(|(c, _)| plant_name(c.plant) == "physics")
        .unwrap_or(&cases[0])
        .0;
    if let Some(summary) = &shown.summary {
        let _ = writeln!(
            out,
            "\n## What `firetwin run` prints for it ({} plant)\n\nThe summary on stdout, as \
             the binary prints it, but for the wall-clock part of its last line:\n\n```text\n{}\n```",
            plant_name(shown.plant),
            without_wall_clock(summary).trim_end()
        );
    }
}
