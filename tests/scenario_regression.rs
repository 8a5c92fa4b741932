//! Every shipped scenario runs with its expected verdict, and its key figures stay inside the
//! bands stored beside it (`scenarios/NAME.expect.toml`), so a change that worsens tracking,
//! timing or coverage fails here: the file's top level on the model-only plant, its
//! `[physics]` table on the Rapier plant.

mod common;

use common::{firetwin, repo_path};

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Expect {
    verdict: String,
    reason: String,
    #[serde(default)]
    bands: std::collections::BTreeMap<String, [f64; 2]>,
    physics: Option<PlantExpect>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantExpect {
    verdict: String,
    reason: String,
    #[serde(default)]
    bands: std::collections::BTreeMap<String, [f64; 2]>,
}

fn lookup<'a>(json: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    path.split('.').try_fold(json, |v, key| v.get(key))
}

fn check(name: &str) -> Vec<String> {
    let expect: Expect = toml::from_str(
        &std::fs::read_to_string(repo_path(&format!("scenarios/{name}.expect.toml"))).unwrap(),
    )
    .unwrap();
    let mut problems = check_on(
        name,
        "model",
        &expect.verdict,
        &expect.reason,
        &expect.bands,
    );
    match &expect.physics {
        Some(p) => problems.extend(check_on(name, "physics", &p.verdict, &p.reason, &p.bands)),
        None => problems.push(format!("{name}: no [physics] expectation")),
    }
    problems
}

fn check_on(
    name: &str,
    plant: &str,
    verdict_want: &str,
    reason_want: &str,
    bands: &std::collections::BTreeMap<String, [f64; 2]>,
) -> Vec<String> {
    let scenario = format!("scenarios/{name}.toml");
    let out = firetwin(&["run", &scenario, "--plant", plant, "--quiet", "--json"]);
    let name = format!("{name} ({plant})");
    let code = out.status.code();
    let mut problems = Vec::new();
    if verdict_want == "refused" {
        let stderr = String::from_utf8_lossy(&out.stderr);
        if code != Some(2) || !stderr.contains(reason_want) {
            problems.push(format!(
                "{name}: expected a refusal with '{reason_want}', got exit {code:?}: {stderr}"
            ));
        }
        return problems;
    }
    let report: serde_json::Value = match serde_json::from_slice(&out.stdout) {
        Ok(r) => r,
        Err(e) => {
            return vec![format!(
                "{name}: no report ({e}), exit {code:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            )]
        }
    };
    let verdict = report["verdict"].as_str().unwrap_or("");
    let reason = report["reason"].as_str().unwrap_or("");
    let want_code = if verdict_want == "pass" { 0 } else { 1 };
    if verdict != verdict_want || !reason.contains(reason_want) || code != Some(want_code) {
        problems.push(format!(
            "{name}: expected {verdict_want} ('{reason_want}'), got {verdict} ('{reason}'), exit {code:?}"
        ));
    }
    for (key, [lo, hi]) in bands {
        match lookup(&report, key).and_then(|v| v.as_f64()) {
            Some(v) if v >= *lo && v <= *hi => {}
            Some(v) => problems.push(format!("{name}: {key} = {v} outside [{lo}, {hi}]")),
            None => problems.push(format!("{name}: the report has no number at {key}")),
        }
    }
    problems
}

#[test]
fn every_shipped_scenario_has_its_expected_verdict_and_stays_in_its_bands() {
    let mut names: Vec<String> = std::fs::read_dir(repo_path("scenarios"))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            let stem = name.strip_suffix(".toml")?;
            (!stem.ends_with(".expect")).then(|| stem.to_string())
        })
        .collect();
    names.sort();
    assert!(names.len() >= 5, "shipped scenarios: {names:?}");
    let problems: Vec<String> = names.iter().flat_map(|n| check(n)).collect();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    for name in &names {
        assert!(
            repo_path(&format!("scenarios/{name}.expect.toml")).exists(),
            "{name} has no expectation file"
        );
    }
}
