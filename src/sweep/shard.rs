//! `--shard I/N`: a deterministic share of a sweep for one machine of a batch (a Slurm job
//! array, a CI matrix), and joining the pieces again.
//!
//! Shard I of N takes the variants whose index ≡ I − 1 (mod N). Dealing them round-robin
//! rather than in blocks keeps the shards' work even when one axis makes variants slower
//! or faster (an invalid variant costs nothing, a long mission a lot).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::table::{Definition, SweepFile};
use super::SweepError;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 1 ≤ I ≤ N.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |problem: &str| SweepError::Shard {
            arg: text.to_string(),
            problem: problem.to_string(),
        };
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected I/N"))?;
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            return Err(bad("expected I/N with whole numbers"));
        };
        if count == 0 || index == 0 || index > count {
            return Err(bad("needs 1 ≤ I ≤ N"));
        }
        Ok(Self { index, count })
    }

    pub fn contains(&self, variant: usize) -> bool {
        variant % self.count == self.index - 1
    }

    /// The variants of this shard out of `total`, in order.
    pub fn variants(&self, total: usize) -> Vec<usize> {
        (self.index - 1..total).step_by(self.count).collect()
    }
}

/// The first field in which two definitions differ, as `its FIELD is A, the sweep's B`.
pub fn difference(piece: &Definition, sweep: &Definition) -> String {
    let field = |name: &str, a: String, b: String| format!("its {name} is {a}, the sweep's {b}");
    if piece.firetwin != sweep.firetwin {
        field(
            "firetwin version",
            piece.firetwin.clone(),
            sweep.firetwin.clone(),
        )
    } else if piece.scenario != sweep.scenario {
        field("scenario", piece.scenario.clone(), sweep.scenario.clone())
    } else if piece.inputs_fnv1a != sweep.inputs_fnv1a {
        field(
            "inputs' hash (inputs_fnv1a: scenario, URDF, slip model)",
            piece.inputs_fnv1a.clone(),
            sweep.inputs_fnv1a.clone(),
        )
    } else if piece.axes != sweep.axes {
        let axes = |d: &Definition| {
            d.axes
                .iter()
                .map(|a| format!("{}={}:{}:{}", a.key, a.from, a.to, a.n))
                .collect::<Vec<_>>()
                .join(" ")
        };
        field("--set", axes(piece), axes(sweep))
    } else if piece.plant != sweep.plant {
        field(
            "plant",
            format!("{:?}", piece.plant).to_lowercase(),
            format!("{:?}", sweep.plant).to_lowercase(),
        )
    } else {
        field(
            "variant count",
            piece.variants.to_string(),
            sweep.variants.to_string(),
        )
    }
}

/// Whether `piece` is shard `shard` of the sweep `definition`, with exactly its variants'
/// rows; if not, why (naming the shard).
pub fn check_piece(piece: &SweepFile, definition: &Definition, shard: Shard) -> Result<(), String> {
    let name = format!("shard {}/{}", shard.index, shard.count);
    if piece.sweep != *definition {
        return Err(format!(
            "not {name} of this sweep: {}",
            difference(&piece.sweep, definition)
        ));
    }
    match piece.shard {
        None => {
            return Err(format!(
                "not {name}: it is not a shard (it has no shard I/N)"
            ))
        }
        Some(s) if s != shard => {
            return Err(format!("not {name}: it is shard {}/{}", s.index, s.count))
        }
        Some(_) => {}
    }
    let indices: Vec<usize> = piece.rows.iter().map(|r| r.index).collect();
    if indices != shard.variants(definition.variants) {
        return Err(format!(
            "its rows are not the variants of {name} (a truncated or edited file?)"
        ));
    }
    Ok(())
}

/// Joins every shard of one sweep into the file the unsharded sweep writes. Refuses pieces
/// of different sweeps, a shard missing or given twice, and a piece whose rows are not
/// exactly its shard's variants. With `reference`, every piece must be of that sweep (a
/// piece that is not is named as such; without it, the first piece is the reference).
pub fn merge(
    pieces: Vec<(PathBuf, SweepFile)>,
    reference: Option<&Definition>,
) -> Result<SweepFile, SweepError> {
    let bad = |file: &PathBuf, problem: String| SweepError::Merge {
        file: file.clone(),
        problem,
    };
    let (first_file, first) = pieces
        .first()
        .ok_or_else(|| SweepError::Usage("sweep-merge needs the shards' JSON files".into()))?;
    let definition = reference.cloned().unwrap_or_else(|| first.sweep.clone());
    let count = first
        .shard
        .ok_or_else(|| bad(first_file, "not a shard (it has no shard I/N)".into()))?
        .count;
    let mut by_index: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    let mut rows = Vec::with_capacity(definition.variants);
    for (file, piece) in &pieces {
        let shard = piece
            .shard
            .ok_or_else(|| bad(file, "not a shard (it has no shard I/N)".into()))?;
        if piece.sweep != definition {
            let problem = match reference {
                Some(_) => format!(
                    "shard {}/{} is of a different sweep ({}); run it again",
                    shard.index,
                    shard.count,
                    difference(&piece.sweep, &definition)
                ),
                None => format!("belongs to a different sweep than {}", first_file.display()),
            };
            return Err(bad(file, problem));
        }
        if shard.count != count {
            return Err(bad(
                file,
                format!(
                    "is shard {}/{}, the others are of {count}",
                    shard.index, shard.count
                ),
            ));
        }
        if let Some(other) = by_index.insert(shard.index, file) {
            return Err(bad(
                file,
                format!("shard {}/{count} is also {}", shard.index, other.display()),
            ));
        }
        check_piece(piece, &definition, shard).map_err(|problem| bad(file, problem))?;
        rows.extend(piece.rows.iter().cloned());
    }
    if let Some(missing) = (1..=count).find(|i| !by_index.contains_key(i)) {
        return Err(SweepError::Usage(format!(
            "shard {missing}/{count} is missing"
        )));
    }
    rows.sort_by_key(|r| r.index);
    Ok(SweepFile {
        sweep: definition,
        shard: None,
        rows,
    })
}
